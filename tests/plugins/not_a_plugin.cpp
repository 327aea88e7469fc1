// A shared library without poltrack's entry points: loading it must be refused as
// "not a poltrack plugin" with dlsym's words (tests/test_plugins.cpp).
extern "C" __attribute__((visibility("default"))) int poltrack_test_unrelated_function() { return 42; }
