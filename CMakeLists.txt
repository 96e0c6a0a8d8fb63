## meshtie: linear elasticity of independently meshed, bonded bodies (deal.II 9.4)
cmake_minimum_required(VERSION 3.13.4)

find_package(deal.II 9.4 REQUIRED
  HINTS ${deal.II_DIR} ${DEAL_II_DIR} $ENV{DEAL_II_DIR})

# Name every deal.II feature meshtie needs that this installation lacks.
set(_missing "")
foreach(_feature MPI TRILINOS P4EST METIS HDF5 GMSH LAPACK)
  if(NOT DEAL_II_WITH_${_feature})
    list(APPEND _missing ${_feature})
  endif()
endforeach()
if(_missing)
  message(FATAL_ERROR
    "\nmeshtie needs a deal.II configured with: MPI TRILINOS P4EST METIS HDF5 GMSH LAPACK.\n"
    "The deal.II found at ${DEAL_II_PATH} lacks: ${_missing}.\n"
    "On Debian 12 install 'libdeal.ii-dev' (see scripts/setup.sh), or point "
    "-DDEAL_II_DIR to a deal.II built with these features.\n")
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Debug or Release" FORCE)
endif()

deal_ii_initialize_cached_variables()

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  message(STATUS "Using ccache: ${CCACHE_PROGRAM}")
endif()

project(meshtie CXX)
set(MESHTIE_VERSION "0.1.0")

file(GLOB_RECURSE _lib_sources ${CMAKE_SOURCE_DIR}/source/*/*.cc)
add_library(meshtie_lib SHARED ${_lib_sources})
target_include_directories(meshtie_lib PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_definitions(meshtie_lib PUBLIC MESHTIE_VERSION="${MESHTIE_VERSION}")
deal_ii_setup_target(meshtie_lib)
# summary.json is written by nlohmann::json (Debian: nlohmann-json3-dev),
# included by source/base/json.cc only
find_package(nlohmann_json 3 QUIET)
if(NOT nlohmann_json_FOUND)
  message(FATAL_ERROR "\nmeshtie needs nlohmann::json 3 (Debian: apt-get install "
    "nlohmann-json3-dev; see scripts/setup.sh).\n")
endif()
target_link_libraries(meshtie_lib nlohmann_json::nlohmann_json)
# binary gmsh files and other format versions are converted by the gmsh
# library (Debian: libgmsh-dev, which deal.II's gmsh support uses too)
find_path(GMSH_INCLUDE_DIR gmsh.h)
find_library(GMSH_LIBRARY gmsh)
if(NOT GMSH_INCLUDE_DIR OR NOT GMSH_LIBRARY)
  message(FATAL_ERROR "\nmeshtie needs the gmsh library and its header gmsh.h "
    "(Debian: apt-get install libgmsh-dev; see scripts/setup.sh).\n")
endif()
target_include_directories(meshtie_lib PRIVATE ${GMSH_INCLUDE_DIR})
target_link_libraries(meshtie_lib ${GMSH_LIBRARY})

add_executable(meshtie ${CMAKE_SOURCE_DIR}/source/main.cc)
target_link_libraries(meshtie meshtie_lib)
deal_ii_setup_target(meshtie)

# Helper for tests that must fail: runs meshtie, prints its output and
# succeeds only if meshtie exited with a non-zero status.
add_executable(meshtie_expect_failure ${CMAKE_SOURCE_DIR}/tests/expect_failure.cc)
target_compile_definitions(meshtie_expect_failure PRIVATE
  MESHTIE_EXECUTABLE="$<TARGET_FILE:meshtie>"
  MPIEXEC_EXECUTABLE="${DEAL_II_MPIEXEC}"
  TESTS_SOURCE_DIR="${CMAKE_SOURCE_DIR}/tests")
add_dependencies(meshtie_expect_failure meshtie)
# relink (and so rerun the tests that use it) whenever meshtie changes
set_property(TARGET meshtie_expect_failure APPEND PROPERTY
  LINK_DEPENDS $<TARGET_FILE:meshtie>)

enable_testing()
# deal.II's harness compares with numdiff at fixed tolerances; meshtie's own
# (tests/README.md) come from a wrapper that replaces them.
find_program(MESHTIE_REAL_NUMDIFF numdiff)
if(MESHTIE_REAL_NUMDIFF)
  configure_file(${CMAKE_SOURCE_DIR}/tests/numdiff.in
    ${CMAKE_BINARY_DIR}/numdiff-meshtie @ONLY
    FILE_PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE
                     WORLD_READ WORLD_EXECUTE)
  set(NUMDIFF_EXECUTABLE ${CMAKE_BINARY_DIR}/numdiff-meshtie CACHE FILEPATH
    "numdiff with meshtie's test tolerances" FORCE)
endif()
file(GLOB _test_dirs LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/tests/*)
foreach(_dir ${_test_dirs})
  if(IS_DIRECTORY ${_dir} AND EXISTS ${_dir}/CMakeLists.txt)
    add_subdirectory(${_dir})
  endif()
endforeach()
