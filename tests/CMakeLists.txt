find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module: tests/<module>/*_test.cpp. Tests find shared data through
# INSPECT3D_SHARED_DATA (../shared/data next to the checkout, or $INSPECT3D_TEST_SHARED_DATA;
# test_paths.hpp) and skip when it is absent.
# Suites (per module) with an expensive SetUpTestSuite: each renders or builds for 10-40 s.
set(shared_fixture_suites_sl CalibrationSim CharucoCalibrationSim)
set(shared_fixture_suites_register BunnyLibrary)
set(shared_fixture_suites_apps InspectCli ExperimentVdi2634)
foreach(module core sim cloud sl register inspect thermo apps)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${module} ${srcs})
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_${module} PRIVATE inspect3d GTest::gtest GTest::gtest_main
                                               opencv_core opencv_imgproc opencv_imgcodecs
                                               opencv_structured_light)
  # Paths are found at run time (test_paths.hpp), not compiled in: test objects are then the same
  # in every checkout, so ccache serves them to other clones of the repository (CI's).
  target_compile_options(test_${module} PRIVATE -include test_paths.hpp)
  if(module STREQUAL "apps")
    add_dependencies(test_${module} inspect3d_cli)
  endif()
  if(module STREQUAL "core")
    target_link_libraries(test_${module} PRIVATE inspect3d_occt)  # STEP files made in the tests
  endif()
  # A suite whose fixture renders or builds its data in SetUpTestSuite runs as one ctest test, so
  # the data is made once, not once per case (ctest starts a process per test).
  set(exclude "")
  foreach(suite IN LISTS shared_fixture_suites_${module})
    add_test(NAME ${suite}.AllCases COMMAND test_${module} --gtest_filter=${suite}.*)
    set_tests_properties(${suite}.AllCases PROPERTIES TIMEOUT 600 LABELS ${module})
    string(APPEND exclude "${suite}.*:")
  endforeach()
  set(filter "")
  if(exclude)
    set(filter TEST_FILTER "-${exclude}")
  endif()
  # Labelled by module, so a partial build (e.g. the sanitizer one) can run just its programs.
  gtest_discover_tests(test_${module} ${filter} DISCOVERY_TIMEOUT 60
                       PROPERTIES TIMEOUT 600 LABELS ${module})
endforeach()
