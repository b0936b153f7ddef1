# A host that builds fiberfluid from its sources with add_subdirectory (tests/cmake/build.sh):
# the same target names as the installed package (fiberfluid::fiberfluid, ..._static), the
# flags the sources need set by fiberfluid's own CMakeLists.txt, the usage requirements (include
# folder, C99, libm, SuiteSparse, libccd, FBF_USE_SHARED on Windows) carried by the targets.
cmake_minimum_required(VERSION 3.13)
project(fiberfluid_subdir LANGUAGES C)

set(FBF_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../.." CACHE PATH "the fiberfluid checkout")
add_subdirectory("${FBF_SOURCE_DIR}" fiberfluid)
if(TARGET fiberfluid_cli OR TARGET fbf-tests)
  message(FATAL_ERROR "add_subdirectory built fiberfluid's program or tests (only the library is asked for)")
endif()

add_executable(app ../main.c)
target_link_libraries(app PRIVATE fiberfluid::fiberfluid)
target_compile_definitions(app PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")

add_executable(app_static ../main.c)
target_link_libraries(app_static PRIVATE fiberfluid::fiberfluid_static)
target_compile_definitions(app_static PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")
