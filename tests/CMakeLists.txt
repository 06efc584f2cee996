find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per module: tests/<module>/*_test.cpp. Tests find shared data through
# INSPECT3D_SHARED_DATA (../shared/data next to the checkout) and skip when it is absent.
get_filename_component(shared_data "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)
foreach(module core sim cloud sl register inspect apps)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*.cpp)
  if(NOT srcs)
    continue()
  endif()
  add_executable(test_${module} ${srcs})
  target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(test_${module} PRIVATE inspect3d GTest::gtest GTest::gtest_main
                                               opencv_core opencv_imgproc opencv_imgcodecs
                                               opencv_structured_light)
  target_compile_definitions(test_${module} PRIVATE
      INSPECT3D_SHARED_DATA="${shared_data}"
      INSPECT3D_CLI="$<TARGET_FILE:inspect3d_cli>"
      INSPECT3D_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(module STREQUAL "apps")
    add_dependencies(test_${module} inspect3d_cli)
  endif()
  # Labelled by module, so a partial build (e.g. the sanitizer one) can run just its programs.
  gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 LABELS ${module})
endforeach()
