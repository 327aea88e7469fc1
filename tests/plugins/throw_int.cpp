// A test plugin whose registration throws what is not a std::exception (an int): the
// loader must turn it into an error naming the plugin, not let it end the program
// (tests/test_plugins.cpp).
#include "framework/config/registry.hpp"

namespace poltrack {

void register_throw_int(Registry&) { throw 42; }

}  // namespace poltrack
