# Every C++ file of the project is laid out as .clang-format says: clang-format
# --dry-run --Werror over the sources (test fixtures excluded).
# cmake -DSOURCE_DIR=... -DCLANG_FORMAT=... -P check_format.cmake
cmake_minimum_required(VERSION 3.25)
set(files "")
foreach(dir framework strategies plants app render bench tests examples)
  file(GLOB_RECURSE found "${SOURCE_DIR}/${dir}/*.cpp" "${SOURCE_DIR}/${dir}/*.hpp")
  list(APPEND files ${found})
endforeach()
list(FILTER files EXCLUDE REGEX "/tests/fixtures/")
execute_process(COMMAND "${CLANG_FORMAT}" --style=file --dry-run --Werror ${files}
                WORKING_DIRECTORY "${SOURCE_DIR}" RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  string(REGEX MATCHALL "[^\n]*error: code should be clang-formatted[^\n]*" bad "${err}")
  list(JOIN bad "\n  " text)
  message(FATAL_ERROR "not laid out as .clang-format says (run clang-format -i on them):\n  ${text}")
endif()
list(LENGTH files n)
message(STATUS "format: ${n} files as .clang-format says")
