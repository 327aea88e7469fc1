# Runs CONFIG afresh with POLTRACK into OUT, then the independent check of its
# exports (tests/check_outputs.py): what the code computes now, not what was committed.
execute_process(COMMAND "${POLTRACK}" run "${CONFIG}" --out "${OUT}" --force --quiet RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "poltrack run ${CONFIG} failed (${rc})")
endif()
execute_process(COMMAND "${PYTHON}" "${CHECK}" "${OUT}" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the independent check of ${OUT} failed (${rc})")
endif()
