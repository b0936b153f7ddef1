# A project that uses an installed fiberfluid through its CMake package (tests/cmake/run.sh
# installs one into a temporary prefix and points CMAKE_PREFIX_PATH at it):
#   app          main.c against the shared library (fiberfluid::fiberfluid)
#   app_static   main.c against the static library and its dependencies
#   liver_drag   the C++ example examples/cpp/liver_drag.cpp (include/fiberfluid.hpp)
cmake_minimum_required(VERSION 3.13)
project(fiberfluid_consumer LANGUAGES C CXX)

find_package(fiberfluid 0.8 REQUIRED)

add_executable(app main.c)
target_link_libraries(app PRIVATE fiberfluid::fiberfluid)
# main.c checks that the library it runs with is the version find_package found.
target_compile_definitions(app PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")

add_executable(app_static main.c)
target_link_libraries(app_static PRIVATE fiberfluid::fiberfluid_static)
target_compile_definitions(app_static PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")

set(FBF_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../.." CACHE PATH
    "the fiberfluid checkout, for examples/cpp/liver_drag.cpp")
add_executable(liver_drag "${FBF_SOURCE_DIR}/examples/cpp/liver_drag.cpp")
target_compile_features(liver_drag PRIVATE cxx_std_17)
set_target_properties(liver_drag PROPERTIES CXX_EXTENSIONS OFF)
target_link_libraries(liver_drag PRIVATE fiberfluid::fiberfluid)
