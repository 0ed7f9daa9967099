# One place for the warning flags and the include root of every navcal target.
function(navcal_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                                           -Wno-sign-conversion -Wnon-virtual-dtor)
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
