# The trial factory, Monte Carlo execution (oneTBB, behind the executor seam), the results store (SQLite),
# atomic files and traces, progress. The git revision is regenerated on every build.
poltrack_layer(engine
  SOURCES trial_factory.cpp runner.cpp montecarlo.cpp executor.cpp store.cpp progress.cpp atomic_file.cpp traces.cpp results_folder.cpp store_integrity.cpp run_cost.cpp merge.cpp
          ${CMAKE_BINARY_DIR}/generated/revision.cpp
  USES config)
add_dependencies(poltrack_engine poltrack_revision)
target_link_libraries(poltrack_engine PRIVATE TBB::tbb SQLite::SQLite3)
