# A host that gets fiberfluid with FetchContent (tests/cmake/build.sh). FBF_FETCH_GIT: a git
# address (e.g. file:///path/to/fiberfluid) and FBF_FETCH_TAG the commit to check out; without
# it, FetchContent takes the checkout FBF_SOURCE_DIR as it is (SOURCE_DIR, no download).
cmake_minimum_required(VERSION 3.14)
project(fiberfluid_fetch LANGUAGES C)
include(FetchContent)

set(FBF_FETCH_GIT "" CACHE STRING "a git address of fiberfluid (empty: FBF_SOURCE_DIR)")
set(FBF_FETCH_TAG "HEAD" CACHE STRING "the commit FetchContent checks out")
set(FBF_SOURCE_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../../.." CACHE PATH "the fiberfluid checkout")
if(FBF_FETCH_GIT)
  FetchContent_Declare(fiberfluid GIT_REPOSITORY "${FBF_FETCH_GIT}" GIT_TAG "${FBF_FETCH_TAG}")
else()
  FetchContent_Declare(fiberfluid SOURCE_DIR "${FBF_SOURCE_DIR}")
endif()
FetchContent_MakeAvailable(fiberfluid)

add_executable(app ../main.c)
target_link_libraries(app PRIVATE fiberfluid::fiberfluid)
target_compile_definitions(app PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")

add_executable(app_static ../main.c)
target_link_libraries(app_static PRIVATE fiberfluid::fiberfluid_static)
target_compile_definitions(app_static PRIVATE FBF_FOUND_VERSION="${fiberfluid_VERSION}")
