cmake_minimum_required(VERSION 3.25)
project(inspect3d VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# ccache (Debian package) when present: rebuilds on 2 cores are slow.
find_program(INSPECT3D_CCACHE ccache)
if(INSPECT3D_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${INSPECT3D_CCACHE})
endif()
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(INSPECT3D_BUILD_TESTS "Build the GoogleTest suites" ON)
option(INSPECT3D_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(INSPECT3D_SANITIZE "Build with -fsanitize=address,undefined" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(INSPECT3D_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs calib3d features2d structured_light
                                          aruco)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(nanoflann REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(ZLIB REQUIRED)  # MAT v5 miCOMPRESSED elements (core/mat_file)
# pyThermoNDT thermograms (thermo/pythermondt_reader): libhdf5 C API from Debian (libhdf5-dev).
# Found by name: FindHDF5 test-compiles C, a language this project does not enable.
find_path(INSPECT3D_HDF5_INCLUDE hdf5.h PATH_SUFFIXES hdf5/serial REQUIRED)
find_library(INSPECT3D_HDF5_LIB NAMES hdf5_serial hdf5 REQUIRED)
add_library(inspect3d_hdf5 INTERFACE)
target_include_directories(inspect3d_hdf5 SYSTEM INTERFACE ${INSPECT3D_HDF5_INCLUDE})
target_link_libraries(inspect3d_hdf5 INTERFACE ${INSPECT3D_HDF5_LIB})
# STEP references (core/step_io): OpenCASCADE 7.6 from Debian. Linked by library name: its CMake
# config refuses to load without the visualization and OCAF packages, which we do not use.
find_path(INSPECT3D_OCCT_INCLUDE STEPControl_Reader.hxx PATH_SUFFIXES opencascade REQUIRED)
add_library(inspect3d_occt INTERFACE)
target_include_directories(inspect3d_occt SYSTEM INTERFACE ${INSPECT3D_OCCT_INCLUDE})
foreach(lib TKSTEP TKSTEPBase TKSTEPAttr TKSTEP209 TKXSBase TKShHealing TKMesh TKTopAlgo TKPrim
            TKBRep TKGeomAlgo TKGeomBase TKG3d TKG2d TKMath TKernel)
  find_library(INSPECT3D_OCCT_${lib} ${lib} REQUIRED)
  target_link_libraries(inspect3d_occt INTERFACE ${INSPECT3D_OCCT_${lib}})
endforeach()

# One library per module, each linked only downward:
#   core <- (sim, sl, cloud) <- register <- inspect <- apps   (docs/architecture.md)
function(inspect3d_module name)
  cmake_parse_arguments(M "" "" "DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  add_library(inspect3d_${name} STATIC ${srcs})
  target_include_directories(inspect3d_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                                   PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(inspect3d_${name} PUBLIC ${M_DEPS} PRIVATE ${M_PRIVATE_DEPS})
  add_library(inspect3d::${name} ALIAS inspect3d_${name})
endfunction()

inspect3d_module(core DEPS Eigen3::Eigen nlohmann_json::nlohmann_json TBB::tbb
                 PRIVATE_DEPS opencv_core opencv_imgcodecs opencv_imgproc tinyobjloader::tinyobjloader
                              ZLIB::ZLIB inspect3d_occt)
inspect3d_module(sim DEPS inspect3d_core embree TBB::tbb)
inspect3d_module(cloud DEPS inspect3d_core nanoflann::nanoflann TBB::tbb)
# Active thermography: thermograms, PPT / TSR / PCT, flaw segmentation (issue 12).
inspect3d_module(thermo DEPS inspect3d_core TBB::tbb PRIVATE_DEPS opencv_core opencv_imgproc inspect3d_hdf5)
inspect3d_module(sl DEPS inspect3d_core TBB::tbb opencv_core opencv_imgproc opencv_calib3d
                 PRIVATE_DEPS opencv_aruco)  # ChArUco boards
# Registration: ICP, coarse pose from texture (OpenCV features + EPnP) and geometry, multi-view.
# sl: views given as capture directories are reconstructed on the fly; sim: a standard library
# built from a CAD mesh renders its keyframes with the virtual scanner.
inspect3d_module(register DEPS inspect3d_cloud inspect3d_sl inspect3d_sim TBB::tbb opencv_core opencv_features2d
                 opencv_calib3d opencv_imgproc)
# Inspection: deviation from a reference, defects, verdicts (issue 9).
inspect3d_module(inspect DEPS inspect3d_register inspect3d_sim TBB::tbb)

# The umbrella library the CLI, tests and benchmarks link.
add_library(inspect3d INTERFACE)
target_link_libraries(inspect3d INTERFACE inspect3d_core inspect3d_sim inspect3d_cloud inspect3d_sl
                                          inspect3d_register inspect3d_inspect inspect3d_thermo)

file(GLOB_RECURSE app_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/apps/inspect3d/*.cpp)
add_executable(inspect3d_cli ${app_srcs})
set_target_properties(inspect3d_cli PROPERTIES OUTPUT_NAME inspect3d
                                               RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_definitions(inspect3d_cli PRIVATE INSPECT3D_VERSION="${PROJECT_VERSION}")
target_link_libraries(inspect3d_cli PRIVATE inspect3d CLI11::CLI11 fmt::fmt opencv_core
                                            opencv_structured_light)

if(INSPECT3D_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(INSPECT3D_BUILD_BENCH)
  add_subdirectory(bench)
endif()
option(INSPECT3D_BUILD_FUZZ "Build the libFuzzer targets of the readers (clang only, docs/fuzzing.md)" OFF)
if(INSPECT3D_BUILD_FUZZ)
  add_subdirectory(fuzz)
endif()
