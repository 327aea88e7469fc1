# The trial factory, Monte Carlo execution (oneTBB, behind the executor seam), the results store (SQLite),
# atomic files and traces, progress. The git revision is regenerated on every build.
poltrack_layer(engine
  SOURCES trial_factory.cpp runner.cpp montecarlo.cpp executor.cpp store.cpp progress.cpp atomic_file.cpp traces.cpp results_folder.cpp store_integrity.cpp run_cost.cpp merge.cpp
          ${CMAKE_BINARY_DIR}/generated/revision.cpp
  USES config)
add_dependencies(poltrack_engine poltrack_revision)
target_link_libraries(poltrack_engine PRIVATE TBB::tbb SQLite::SQLite3)

# Across MPI ranks (mpi/), where CMake found MPI: its own library, so the engine
# itself needs no MPI. The program and the tests see POLTRACK_HAVE_MPI.
if(MPI_CXX_FOUND)
  add_library(poltrack_engine_mpi STATIC mpi/transport.cpp mpi/session.cpp mpi/worker.cpp mpi/rank_zero.cpp)
  add_library(poltrack::engine_mpi ALIAS poltrack_engine_mpi)
  target_link_libraries(poltrack_engine_mpi PUBLIC poltrack::engine MPI::MPI_CXX cereal::cereal PRIVATE TBB::tbb)
endif()
