# Running moments and Student-t intervals, the Wilcoxon signed-rank test, log and recovery histograms.
poltrack_layer(stats SOURCES stats.cpp wilcoxon.cpp USES core)
target_link_libraries(poltrack_stats PRIVATE Boost::headers)
