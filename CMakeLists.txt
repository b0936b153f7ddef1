# fiberfluid: the CMake build of the library (the Makefile stays the reference build; both make the
# same objects from the same flags). docs/embedding.md describes the use.
#
#   cmake -S . -B b -G Ninja && cmake --build b && cmake --install b --prefix /usr/local
#
# Targets: fiberfluid (shared, libfiberfluid.so.MAJOR.MINOR while the major version is 0) and
# fiberfluid_static (libfiberfluid.a), aliased fiberfluid::fiberfluid and
# fiberfluid::fiberfluid_static as the installed package names them, so a host that uses
# add_subdirectory or FetchContent writes the same target_link_libraries line as one that uses
# find_package. Options:
#   FIBERFLUID_SUITESPARSE     CHOLMOD and KLU (default ON when found; OFF = make SUITESPARSE=0)
#   FIBERFLUID_SIMD_DISPATCH   the AVX2 / AVX-512 dense kernels chosen at run time (x86 GCC and
#                              clang; OFF defines FBF_LU_NO_DISPATCH: the baseline kernels only)
#   FIBERFLUID_BUILD_SHARED / FIBERFLUID_BUILD_STATIC   which libraries (both ON)
#   FIBERFLUID_BUILD_CLI       the `fiberfluid` program (ON at top level)
#   FIBERFLUID_BUILD_EXAMPLES  the C examples (OFF)
#   FIBERFLUID_BUILD_TESTS     the Check suite fbf-tests and ctest (ON at top level, when Check
#                              is found)
#   FIBERFLUID_INSTALL         the install rules (ON at top level)
#   FIBERFLUID_WERROR          -Werror as the Makefile (ON at top level)
cmake_minimum_required(VERSION 3.13)

# The version has one source, include/fiberfluid.h (as for the Makefile).
file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/include/fiberfluid.h" _fbf_vlines
     REGEX "^#define FBF_VERSION_(MAJOR|MINOR|PATCH) +[0-9]+")
foreach(_fbf_part MAJOR MINOR PATCH)
  string(REGEX REPLACE ".*#define FBF_VERSION_${_fbf_part} +([0-9]+).*" "\\1" FBF_VERSION_${_fbf_part}
         "${_fbf_vlines}")
endforeach()
project(fiberfluid
        VERSION ${FBF_VERSION_MAJOR}.${FBF_VERSION_MINOR}.${FBF_VERSION_PATCH}
        DESCRIPTION "soft tissue as elastic fibers filled with fluid (Costa method)"
        LANGUAGES C)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  set(_fbf_top ON)
else()
  set(_fbf_top OFF)
  # project() sets fiberfluid_VERSION in this folder only; a host that uses add_subdirectory or
  # FetchContent reads it as one that uses find_package does.
  set(fiberfluid_VERSION "${PROJECT_VERSION}" PARENT_SCOPE)
endif()

# While the major version is 0 the soname carries major.minor (a minor version may break the ABI).
if(FBF_VERSION_MAJOR EQUAL 0)
  set(FBF_SOMAJOR "${FBF_VERSION_MAJOR}.${FBF_VERSION_MINOR}")
else()
  set(FBF_SOMAJOR "${FBF_VERSION_MAJOR}")
endif()

if(_fbf_top AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The Makefile's -O2 -g (RelWithDebInfo adds -DNDEBUG; the library has no assert).
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "the build type" FORCE)
endif()

include(GNUInstallDirs)
include(CheckCSourceCompiles)

option(FIBERFLUID_BUILD_SHARED "build libfiberfluid as a shared library" ON)
option(FIBERFLUID_BUILD_STATIC "build libfiberfluid as a static library" ON)
option(FIBERFLUID_SIMD_DISPATCH "AVX2/AVX-512 dense kernels chosen at run time (x86)" ON)
option(FIBERFLUID_BUILD_CLI "build the fiberfluid command-line program" ${_fbf_top})
option(FIBERFLUID_BUILD_EXAMPLES "build the C examples" OFF)
option(FIBERFLUID_BUILD_TESTS "build the Check suite (fbf-tests) and its ctest entries" ${_fbf_top})
option(FIBERFLUID_INSTALL "install rules for the headers, libraries and packages" ${_fbf_top})
option(FIBERFLUID_PC_RPATH "fiberfluid.pc's Libs carry -Wl,-rpath,${libdir} (prefixes but /usr)" ON)
option(FIBERFLUID_WERROR "treat warnings as errors (as the Makefile does)" ${_fbf_top})
if(NOT FIBERFLUID_BUILD_SHARED AND NOT FIBERFLUID_BUILD_STATIC)
  message(FATAL_ERROR "fiberfluid: FIBERFLUID_BUILD_SHARED and FIBERFLUID_BUILD_STATIC are both OFF")
endif()

# --- dependencies ---
find_path(FBF_CCD_INCLUDE_DIR ccd/ccd.h)
find_library(FBF_CCD_LIBRARY ccd)
if(NOT FBF_CCD_INCLUDE_DIR OR NOT FBF_CCD_LIBRARY)
  message(FATAL_ERROR "fiberfluid needs libccd (Debian: apt-get install libccd-dev)")
endif()
find_library(FBF_M_LIBRARY m) # none on MSVC, where the C library holds the math functions

# SuiteSparse 5 (Debian 12) ships no CMake package: the headers and the six libraries by name.
set(_fbf_ss_names cholmod klu amd colamd btf suitesparseconfig)
find_path(FBF_SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
set(_fbf_ss_found ON)
if(NOT FBF_SUITESPARSE_INCLUDE_DIR)
  set(_fbf_ss_found OFF)
endif()
set(_fbf_ss_libs)
foreach(_fbf_lib IN LISTS _fbf_ss_names)
  find_library(FBF_SS_${_fbf_lib}_LIBRARY ${_fbf_lib})
  if(FBF_SS_${_fbf_lib}_LIBRARY)
    list(APPEND _fbf_ss_libs "${FBF_SS_${_fbf_lib}_LIBRARY}")
  else()
    set(_fbf_ss_found OFF)
  endif()
endforeach()
option(FIBERFLUID_SUITESPARSE "use SuiteSparse (CHOLMOD, KLU) for the sparse solvers" ${_fbf_ss_found})
if(FIBERFLUID_SUITESPARSE AND NOT _fbf_ss_found)
  message(FATAL_ERROR "fiberfluid: FIBERFLUID_SUITESPARSE is ON but SuiteSparse (cholmod.h and "
                      "${_fbf_ss_names}) was not found; install libsuitesparse-dev or set it OFF")
endif()
message(STATUS "fiberfluid ${PROJECT_VERSION}: SuiteSparse ${FIBERFLUID_SUITESPARSE}, "
               "SIMD dispatch ${FIBERFLUID_SIMD_DISPATCH}")

# --- compile flags, as the Makefile's CFLAGS_ALL ---
set(_fbf_private_options)
if(CMAKE_C_COMPILER_ID MATCHES "GNU|Clang")
  list(APPEND _fbf_private_options -Wall -Wextra -Wpedantic -fno-math-errno)
  if(FIBERFLUID_WERROR)
    list(APPEND _fbf_private_options -Werror)
  endif()
  if(CMAKE_C_COMPILER_ID STREQUAL "GNU")
    # As the Makefile: GCC 12.2 at -O2 turns a copy-then-overwrite loop into memset + memcpy
    # through pointers it cannot see the origin of (tests/test_geometry.c, copy_before_overwrite).
    list(APPEND _fbf_private_options -fno-tree-loop-distribute-patterns)
  endif()
elseif(MSVC)
  list(APPEND _fbf_private_options /W3)
endif()
set(_fbf_private_defs FBF_HAVE_SUITESPARSE=$<BOOL:${FIBERFLUID_SUITESPARSE}>)
if(NOT FIBERFLUID_SIMD_DISPATCH)
  list(APPEND _fbf_private_defs FBF_LU_NO_DISPATCH)
endif()
if(MSVC)
  list(APPEND _fbf_private_defs _CRT_SECURE_NO_WARNINGS)
endif()

file(GLOB FBF_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.c")

# One object library, compiled as position-independent code, makes both libraries (as the
# Makefile's one set of objects does). FBF_BUILD_SHARED marks the exports __declspec(dllexport)
# on Windows; on ELF the objects are compiled with hidden visibility and FBF_API marks the
# exports visibility("default"), so the shared library exports fbf_* only.
add_library(fiberfluid_objects OBJECT ${FBF_SOURCES})
set_target_properties(fiberfluid_objects PROPERTIES
  POSITION_INDEPENDENT_CODE ON
  C_VISIBILITY_PRESET hidden
  C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_include_directories(fiberfluid_objects PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}/include" "${CMAKE_CURRENT_SOURCE_DIR}/src"
  "${FBF_CCD_INCLUDE_DIR}")
if(FIBERFLUID_SUITESPARSE)
  target_include_directories(fiberfluid_objects PRIVATE "${FBF_SUITESPARSE_INCLUDE_DIR}")
endif()
target_compile_options(fiberfluid_objects PRIVATE ${_fbf_private_options})
target_compile_definitions(fiberfluid_objects PRIVATE ${_fbf_private_defs})
if(FIBERFLUID_BUILD_SHARED AND WIN32)
  # A DLL's objects must not serve a static library too (dllexport in a .lib is wrong): on
  # Windows the shared library compiles its own objects below.
  set(_fbf_shared_own_objects ON)
else()
  set(_fbf_shared_own_objects OFF)
endif()

set(_fbf_link_libs "${FBF_CCD_LIBRARY}")
if(FIBERFLUID_SUITESPARSE)
  set(_fbf_link_libs ${_fbf_ss_libs} ${_fbf_link_libs}) # (list(PREPEND) needs CMake 3.15)
endif()
if(FBF_M_LIBRARY)
  list(APPEND _fbf_link_libs "${FBF_M_LIBRARY}")
endif()

# fbf_usage TARGET: the usage requirements every host needs (the include folder, C99).
function(fbf_usage target)
  target_include_directories(${target} PUBLIC
    "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>"
    "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
  target_compile_features(${target} PUBLIC c_std_99)
  set_target_properties(${target} PROPERTIES OUTPUT_NAME fiberfluid)
endfunction()

set(_fbf_targets)
if(FIBERFLUID_BUILD_STATIC)
  add_library(fiberfluid_static STATIC $<TARGET_OBJECTS:fiberfluid_objects>)
  fbf_usage(fiberfluid_static)
  # PRIVATE: a static library's dependencies still travel to the host's link line
  # ($<LINK_ONLY:...>), without their include folders.
  # In the installed package a library from the linker's default folders is named (cholmod,
  # ccd, m: as the Makefile's package names them, so it does not pin this machine's paths), any
  # other by its full path.
  set(_fbf_static_links)
  foreach(_fbf_lib IN LISTS _fbf_link_libs)
    get_filename_component(_fbf_dir "${_fbf_lib}" DIRECTORY)
    get_filename_component(_fbf_lname "${_fbf_lib}" NAME_WE)
    string(REGEX REPLACE "^lib" "" _fbf_lname "${_fbf_lname}")
    if(_fbf_dir IN_LIST CMAKE_C_IMPLICIT_LINK_DIRECTORIES)
      list(APPEND _fbf_static_links "$<BUILD_INTERFACE:${_fbf_lib}>$<INSTALL_INTERFACE:${_fbf_lname}>")
    else()
      list(APPEND _fbf_static_links "${_fbf_lib}")
    endif()
  endforeach()
  target_link_libraries(fiberfluid_static PRIVATE ${_fbf_static_links})
  if(MSVC)
    set_target_properties(fiberfluid_static PROPERTIES OUTPUT_NAME fiberfluid_static)
  endif()
  add_library(fiberfluid::fiberfluid_static ALIAS fiberfluid_static)
  list(APPEND _fbf_targets fiberfluid_static)
endif()

if(FIBERFLUID_BUILD_SHARED)
  if(_fbf_shared_own_objects)
    add_library(fiberfluid SHARED ${FBF_SOURCES})
    target_include_directories(fiberfluid PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src"
                               "${FBF_CCD_INCLUDE_DIR}")
    if(FIBERFLUID_SUITESPARSE)
      target_include_directories(fiberfluid PRIVATE "${FBF_SUITESPARSE_INCLUDE_DIR}")
    endif()
    target_compile_options(fiberfluid PRIVATE ${_fbf_private_options})
    target_compile_definitions(fiberfluid PRIVATE ${_fbf_private_defs} FBF_BUILD_SHARED)
  else()
    add_library(fiberfluid SHARED $<TARGET_OBJECTS:fiberfluid_objects>)
  endif()
  fbf_usage(fiberfluid)
  # A host of the DLL declares the functions __declspec(dllimport) (the header's FBF_USE_SHARED);
  # harmless elsewhere.
  target_compile_definitions(fiberfluid INTERFACE $<$<PLATFORM_ID:Windows>:FBF_USE_SHARED>)
  target_link_libraries(fiberfluid PRIVATE ${_fbf_link_libs})
  set_target_properties(fiberfluid PROPERTIES
    VERSION ${PROJECT_VERSION} SOVERSION ${FBF_SOMAJOR}
    WINDOWS_EXPORT_ALL_SYMBOLS OFF)
  add_library(fiberfluid::fiberfluid ALIAS fiberfluid)
  list(APPEND _fbf_targets fiberfluid)
endif()

# What the programs below link: the static library when there is one (as the Makefile).
if(FIBERFLUID_BUILD_STATIC)
  set(_fbf_program_lib fiberfluid_static)
else()
  set(_fbf_program_lib fiberfluid)
endif()

# --- the command-line program ---
if(FIBERFLUID_BUILD_CLI)
  file(GLOB _fbf_cli_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/cli/*.c"
       "${CMAKE_CURRENT_SOURCE_DIR}/examples/common/svg*.c")
  add_executable(fiberfluid_cli ${_fbf_cli_sources})
  set_target_properties(fiberfluid_cli PROPERTIES OUTPUT_NAME fiberfluid
                        C_STANDARD 99 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
  target_include_directories(fiberfluid_cli PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/cli"
                             "${CMAKE_CURRENT_SOURCE_DIR}/examples/common")
  target_compile_options(fiberfluid_cli PRIVATE ${_fbf_private_options})
  target_link_libraries(fiberfluid_cli PRIVATE ${_fbf_program_lib})
endif()

# --- examples ---
if(FIBERFLUID_BUILD_EXAMPLES)
  file(GLOB _fbf_ex_common CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/examples/common/*.c")
  add_library(fiberfluid_example_common STATIC ${_fbf_ex_common})
  target_include_directories(fiberfluid_example_common PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/examples/common")
  target_link_libraries(fiberfluid_example_common PUBLIC ${_fbf_program_lib})
  target_compile_options(fiberfluid_example_common PRIVATE ${_fbf_private_options})
  file(GLOB _fbf_examples CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/examples/*.c")
  foreach(_fbf_ex IN LISTS _fbf_examples)
    get_filename_component(_fbf_name "${_fbf_ex}" NAME_WE)
    add_executable(fbf_example_${_fbf_name} "${_fbf_ex}")
    set_target_properties(fbf_example_${_fbf_name} PROPERTIES OUTPUT_NAME ${_fbf_name}
                          RUNTIME_OUTPUT_DIRECTORY "${CMAKE_CURRENT_BINARY_DIR}/examples")
    target_compile_options(fbf_example_${_fbf_name} PRIVATE ${_fbf_private_options})
    target_link_libraries(fbf_example_${_fbf_name} PRIVATE fiberfluid_example_common)
  endforeach()
endif()

# --- the Check suite: fbf-tests, one ctest entry per suite ---
if(FIBERFLUID_BUILD_TESTS)
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(FBF_CHECK QUIET IMPORTED_TARGET check)
  endif()
  if(NOT FIBERFLUID_BUILD_STATIC)
    message(STATUS "fiberfluid: the tests need FIBERFLUID_BUILD_STATIC (private symbols); skipped")
  elseif(NOT FBF_CHECK_FOUND)
    message(STATUS "fiberfluid: Check not found (libcheck / check.pc): the tests are skipped")
  else()
    enable_testing()
    file(GLOB _fbf_test_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/tests/*.c")
    # The tests may include private headers and call hidden functions: they are linked with the
    # objects themselves, not through the library's exports.
    add_executable(fbf-tests ${_fbf_test_sources}
                   "${CMAKE_CURRENT_SOURCE_DIR}/examples/common/breast_study.c")
    set_target_properties(fbf-tests PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                          "${CMAKE_CURRENT_BINARY_DIR}/tests" C_STANDARD 99 C_EXTENSIONS OFF)
    target_include_directories(fbf-tests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/src"
      "${CMAKE_CURRENT_SOURCE_DIR}/tests" "${CMAKE_CURRENT_SOURCE_DIR}/examples/common")
    if(FIBERFLUID_SUITESPARSE)
      target_include_directories(fbf-tests PRIVATE "${FBF_SUITESPARSE_INCLUDE_DIR}")
    endif()
    target_compile_options(fbf-tests PRIVATE ${_fbf_private_options})
    target_compile_definitions(fbf-tests PRIVATE ${_fbf_private_defs})
    find_package(Threads REQUIRED)
    target_link_libraries(fbf-tests PRIVATE fiberfluid_static PkgConfig::FBF_CHECK
                          ${_fbf_link_libs} Threads::Threads)
    set(FIBERFLUID_TEST_SUITES "abi;mesh;setters;float_input" CACHE STRING
        "the Check suites ctest runs (CK_RUN_SUITE names; the Makefile's make test runs them all)")
    get_filename_component(_fbf_meshes "${CMAKE_CURRENT_SOURCE_DIR}/../shared/meshes" ABSOLUTE)
    foreach(_fbf_suite IN LISTS FIBERFLUID_TEST_SUITES)
      add_test(NAME suite_${_fbf_suite} COMMAND fbf-tests)
      set_tests_properties(suite_${_fbf_suite} PROPERTIES
        ENVIRONMENT "CK_RUN_SUITE=${_fbf_suite};FBF_MESHES=${_fbf_meshes}")
    endforeach()
  endif()
endif()

# --- install: headers, libraries, the exported targets, the CMake package, fiberfluid.pc ---
if(FIBERFLUID_INSTALL)
  include(CMakePackageConfigHelpers)
  set(FBF_CMAKE_DIR "${CMAKE_INSTALL_LIBDIR}/cmake/fiberfluid")
  install(FILES include/fiberfluid.h include/fiberfluid.hpp
          DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  file(GLOB _fbf_subheaders "${CMAKE_CURRENT_SOURCE_DIR}/include/fiberfluid/*.h")
  install(FILES ${_fbf_subheaders} DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/fiberfluid")
  install(TARGETS ${_fbf_targets} EXPORT fiberfluid-targets
          ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
          RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}"
          INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
  install(EXPORT fiberfluid-targets NAMESPACE fiberfluid:: DESTINATION "${FBF_CMAKE_DIR}")
  if(FIBERFLUID_BUILD_CLI)
    install(TARGETS fiberfluid_cli RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
  endif()
  # The version file is the Makefile's (cmake/fiberfluid-config-version.cmake.in); the config
  # file loads the exported targets and sets the same variables as the Makefile's.
  set(FBF_VERSION "${PROJECT_VERSION}")
  set(FBF_SIZEOF_VOID_P "${CMAKE_SIZEOF_VOID_P}")
  configure_file(cmake/fiberfluid-config-version.cmake.in
                 "${CMAKE_CURRENT_BINARY_DIR}/fiberfluid-config-version.cmake" @ONLY)
  configure_file(cmake/fiberfluid-config-targets.cmake.in
                 "${CMAKE_CURRENT_BINARY_DIR}/fiberfluid-config.cmake" @ONLY)
  install(FILES "${CMAKE_CURRENT_BINARY_DIR}/fiberfluid-config.cmake"
                "${CMAKE_CURRENT_BINARY_DIR}/fiberfluid-config-version.cmake"
          DESTINATION "${FBF_CMAKE_DIR}")

  # fiberfluid.pc as the Makefile writes it (cmake/fiberfluid.pc.in).
  set(FBF_PC_LIBS_PRIVATE)
  foreach(_fbf_lib IN LISTS _fbf_link_libs)
    get_filename_component(_fbf_lname "${_fbf_lib}" NAME_WE)
    string(REGEX REPLACE "^lib" "" _fbf_lname "${_fbf_lname}")
    string(APPEND FBF_PC_LIBS_PRIVATE " -l${_fbf_lname}")
  endforeach()
  string(STRIP "${FBF_PC_LIBS_PRIVATE}" FBF_PC_LIBS_PRIVATE)
  set(FBF_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(FBF_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}")
    set(FBF_PC_LIBDIR "${CMAKE_INSTALL_LIBDIR}")
  endif()
  if(IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
    set(FBF_PC_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}")
  endif()
  # ${prefix} is the install prefix, known only at install time (cmake --install --prefix), and
  # with it the rpath: -Wl,-rpath,${libdir} in Libs unless the prefix is /usr (whose libdir the
  # dynamic loader searches anyway), as `make install` does (docs/embedding.md).
  set(FBF_PC_PREFIX "@FBF_PC_PREFIX@") # kept for the install step
  set(FBF_PC_RPATH "@FBF_PC_RPATH@")
  if(FIBERFLUID_PC_RPATH)
    set(_fbf_rpath_on 1)
  else()
    set(_fbf_rpath_on 0)
  endif()
  foreach(_fbf_pc fiberfluid fiberfluid-static)
    configure_file(cmake/${_fbf_pc}.pc.in "${CMAKE_CURRENT_BINARY_DIR}/${_fbf_pc}.pc.in" @ONLY)
    install(CODE "
      file(READ \"${CMAKE_CURRENT_BINARY_DIR}/${_fbf_pc}.pc.in\" _fbf_pc)
      string(REPLACE \"@FBF_PC_PREFIX@\" \"\${CMAKE_INSTALL_PREFIX}\" _fbf_pc \"\${_fbf_pc}\")
      if(CMAKE_INSTALL_PREFIX STREQUAL \"/usr\" OR NOT ${_fbf_rpath_on})
        string(REPLACE \"@FBF_PC_RPATH@\" \"\" _fbf_pc \"\${_fbf_pc}\")
      else()
        string(REPLACE \"@FBF_PC_RPATH@\" \" -Wl,-rpath,\\\${libdir}\" _fbf_pc \"\${_fbf_pc}\")
      endif()
      file(WRITE \"${CMAKE_CURRENT_BINARY_DIR}/${_fbf_pc}.pc\" \"\${_fbf_pc}\")")
    install(FILES "${CMAKE_CURRENT_BINARY_DIR}/${_fbf_pc}.pc"
            DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")
  endforeach()
endif()
