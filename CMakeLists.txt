cmake_minimum_required(VERSION 3.22)
project(unfold VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(UNFOLD_BUILD_TESTS "Build the GoogleTest suite" ON)
option(UNFOLD_BUILD_BENCH "Build the benchmarks" ON)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
find_package(LibLZMA REQUIRED)
find_package(PNG REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_library(TETGEN_LIBRARY NAMES tet REQUIRED)
find_path(TETGEN_INCLUDE_DIR tetgen.h REQUIRED)
find_library(CHOLMOD_LIBRARY NAMES cholmod REQUIRED)
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(MUMPS_LIBRARY NAMES dmumps_seq REQUIRED)
find_path(MUMPS_INCLUDE_DIR dmumps_c.h REQUIRED)
# METIS (libmetis-dev): the Newton matrix's ordering. Debian's sequential MUMPS is built without
# it (ICNTL(7) = 5 silently falls back to SCOTCH), so it is computed here and passed in.
find_library(METIS_LIBRARY NAMES metis REQUIRED)
find_path(METIS_INCLUDE_DIR metis.h REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenSSL REQUIRED)  # SHA-256 content hashes of indexed shapes
find_package(SQLite3 REQUIRED)
# OpenCV: SIFT features and k-means for CM-BOF. Debian's -dev packages of the individual modules
# ship no CMake config (that comes with the libopencv-dev meta package), so find the parts.
find_path(OPENCV_INCLUDE_DIR opencv2/features2d.hpp PATH_SUFFIXES opencv4 REQUIRED)
# Spectra (libspectra-dev, header-only): Lanczos eigenpairs of the Laplacian for heat kernel signatures.
find_path(SPECTRA_INCLUDE_DIR Spectra/SymEigsShiftSolver.h REQUIRED)
foreach(module core imgproc flann features2d)
  find_library(OPENCV_${module}_LIBRARY NAMES opencv_${module} REQUIRED)
  list(APPEND OPENCV_LIBRARIES ${OPENCV_${module}_LIBRARY})
endforeach()

# The library: every .cpp under src/unfold, one stage per folder.
file(GLOB_RECURSE UNFOLD_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/unfold/*.cpp)
add_library(unfold_lib STATIC ${UNFOLD_SOURCES})
target_include_directories(unfold_lib PUBLIC ${CMAKE_SOURCE_DIR}/src ${TETGEN_INCLUDE_DIR} ${CHOLMOD_INCLUDE_DIR} ${MUMPS_INCLUDE_DIR} ${METIS_INCLUDE_DIR} ${OPENCV_INCLUDE_DIR} ${SPECTRA_INCLUDE_DIR})
target_compile_definitions(unfold_lib PUBLIC TETLIBRARY CGAL_DISABLE_ROUNDING_MATH_CHECK=ON)
target_link_libraries(unfold_lib PUBLIC
  Eigen3::Eigen CGAL::CGAL TBB::tbb fmt::fmt nlohmann_json::nlohmann_json
  ZLIB::ZLIB LibLZMA::LibLZMA PNG::PNG PkgConfig::IPOPT
  ${TETGEN_LIBRARY} ${CHOLMOD_LIBRARY} ${MUMPS_LIBRARY} ${METIS_LIBRARY} Threads::Threads
  OpenSSL::Crypto SQLite::SQLite3 ${OPENCV_LIBRARIES})
target_compile_options(unfold_lib PRIVATE -Wall -Wextra -Wno-unused-parameter)

# The CLI: main and shared conventions in apps/, one file per command in apps/commands/.
file(GLOB UNFOLD_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/apps/*.cpp ${CMAKE_SOURCE_DIR}/apps/commands/*.cpp)
add_executable(unfold ${UNFOLD_APP_SOURCES})
target_include_directories(unfold PRIVATE ${CMAKE_SOURCE_DIR}/apps)
target_link_libraries(unfold PRIVATE unfold_lib CLI11::CLI11)
target_compile_definitions(unfold PRIVATE UNFOLD_VERSION="${PROJECT_VERSION}")

if(UNFOLD_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  file(GLOB_RECURSE UNFOLD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/*.cpp)
  add_executable(unfold_tests ${UNFOLD_TEST_SOURCES})
  target_include_directories(unfold_tests PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(unfold_tests PRIVATE unfold_lib GTest::gtest GTest::gtest_main)
  # Tests find the shared benchmark meshes and the CLI through these paths.
  target_compile_definitions(unfold_tests PRIVATE
    UNFOLD_DATA_DIR="${CMAKE_SOURCE_DIR}/../shared/data"
    UNFOLD_FUZZ_REGRESSIONS_DIR="${CMAKE_SOURCE_DIR}/tests/io/fuzz_regressions"
    UNFOLD_CLI_PATH="$<TARGET_FILE:unfold>")
  add_dependencies(unfold_tests unfold)
  include(GoogleTest)
  gtest_discover_tests(unfold_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

if(UNFOLD_BUILD_BENCH)
  file(GLOB UNFOLD_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
  foreach(src ${UNFOLD_BENCH_SOURCES})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE unfold_lib CLI11::CLI11)
  endforeach()
endif()
