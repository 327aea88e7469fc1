// The git revision of the build (generated at build time by cmake/revision.cmake);
// a store remembers it, so results of different builds are never mixed.
#pragma once

namespace poltrack {

const char* git_revision();

}  // namespace poltrack
