# Running moments and Student-t intervals, Kaplan-Meier medians, expected running times, the Wilcoxon signed-rank test, log and recovery histograms.
poltrack_layer(stats SOURCES stats.cpp wilcoxon.cpp kaplan_meier.cpp ert.cpp USES core)
# The bootstrap of expected running times runs its resamples in parallel.
target_link_libraries(poltrack_stats PRIVATE Boost::headers TBB::tbb)
