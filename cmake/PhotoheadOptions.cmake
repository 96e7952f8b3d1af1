# Compiler flags shared by every photohead target.
find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

add_library(photohead_flags INTERFACE)
target_compile_options(photohead_flags INTERFACE -Wall -Wextra -Wno-unused-parameter)
if(PHOTOHEAD_SANITIZE)
  target_compile_options(photohead_flags INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer)
  target_link_options(photohead_flags INTERFACE -fsanitize=address,undefined)
endif()

# photohead_include_dir(FOLDER OUT): an include root that holds only FOLDER (a symlink
# build/include/FOLDER/FOLDER -> the source folder), so "FOLDER/x.h" resolves for a target that
# links FOLDER's library and for no other: a header of a library that is not linked does not
# compile, and the layering in docs/ARCHITECTURE.md is checked by every build.
function(photohead_include_dir folder out)
  set(root ${CMAKE_BINARY_DIR}/include/${folder})
  if(NOT EXISTS ${root}/${folder})
    file(MAKE_DIRECTORY ${root})
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  endif()
  set(${out} ${root} PARENT_SCOPE)
endfunction()

# photohead_add_library(NAME SOURCES ... [PUBLIC libs] [PRIVATE libs]): a static library of the
# folder it is declared in. Its headers are "FOLDER/x.h"; FOLDER/internal/ holds the headers
# that only the library's own sources and tests include (they may use cv:: or CGAL:: types).
function(photohead_add_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  file(RELATIVE_PATH folder ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR})
  photohead_include_dir(${folder} include_root)
  target_include_directories(${name} PUBLIC ${include_root})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC} PRIVATE photohead_flags ${ARG_PRIVATE})
endfunction()
