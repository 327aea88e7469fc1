# Running moments and Student-t intervals, Kaplan-Meier medians, the Wilcoxon signed-rank test, log and recovery histograms.
poltrack_layer(stats SOURCES stats.cpp wilcoxon.cpp kaplan_meier.cpp USES core)
target_link_libraries(poltrack_stats PRIVATE Boost::headers)
