# One place for the warning flags and the include root of every navcal target.
function(navcal_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
  if(NAVCAL_PCH)
    target_compile_options(${target} PRIVATE -Winvalid-pch)  # a precompiled header that is not used says so
  endif()
endfunction()

# navcal_precompile_headers(target HEADER...): the standard headers below and the given third-party
# headers are parsed once per target instead of once per file (CMake's precompiled headers; about
# 1.5 s a header a file, most of a small file's compile time). Only headers of libraries the target
# links: a precompiled header must not let a file include what its target does not link. Build with
# -DNAVCAL_PCH=OFF to check that every file includes what it uses.
set(NAVCAL_PCH_STANDARD <algorithm> <cmath> <cstdint> <filesystem> <fstream> <functional> <map> <memory>
                        <optional> <sstream> <string> <vector>)
function(navcal_precompile_headers target)
  if(NAVCAL_PCH)
    target_precompile_headers(${target} PRIVATE ${NAVCAL_PCH_STANDARD} ${ARGN})
  endif()
endfunction()

# navcal_include_root(target PATH): the target's public include root is a folder of the build tree
# that holds PATH (a symbolic link to the source folder) and nothing else, so that its users can
# include "PATH/..." and nothing beside it. A library that does not link another cannot include it:
# the include direction is the link direction, enforced by the compiler (tests/layout checks it).
function(navcal_include_root target path)
  set(root ${PROJECT_BINARY_DIR}/include_roots/${target})
  get_filename_component(parent ${root}/${path} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${path} ${root}/${path} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
endfunction()
