# libFuzzer targets, one per reader of inspect3d_core (docs/fuzzing.md). Opt-in from the top level
# with -DINSPECT3D_BUILD_FUZZ=ON, in a build directory of its own (scripts/fuzz.sh uses build-fuzz):
# the option instruments inspect3d_core itself, so nothing else should be built or run from there.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "INSPECT3D_BUILD_FUZZ needs clang (libFuzzer): configure with CXX=clang++")
endif()

# The library gets coverage instrumentation and the sanitizers but not libFuzzer's main. Every UB
# report aborts (-fno-sanitize-recover), so libFuzzer sees it as a crash and saves the input.
# Assertions stay on (-UNDEBUG): a reader tripping an assert on bad data is a finding too.
set(INSPECT3D_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all
                         -fno-omit-frame-pointer -UNDEBUG)
target_compile_options(inspect3d_core PRIVATE -fsanitize=fuzzer-no-link ${INSPECT3D_FUZZ_FLAGS})

add_library(inspect3d_fuzz_common STATIC fuzz_common.cpp)
target_link_libraries(inspect3d_fuzz_common PUBLIC inspect3d_core)
target_compile_options(inspect3d_fuzz_common PRIVATE -fsanitize=fuzzer-no-link
                                                     ${INSPECT3D_FUZZ_FLAGS})

# tinyobjloader is a Debian shared library without instrumentation, which would leave the OBJ
# target blind inside the parser. Its header-only implementation is compiled here with the
# sanitizers; the executable's definitions take precedence over the shared library's.
add_library(inspect3d_fuzz_tinyobj OBJECT tinyobj_instrumented.cpp)
target_link_libraries(inspect3d_fuzz_tinyobj PRIVATE tinyobjloader::tinyobjloader)
target_compile_options(inspect3d_fuzz_tinyobj PRIVATE -fsanitize=fuzzer-no-link
                                                      ${INSPECT3D_FUZZ_FLAGS} -w)

set(INSPECT3D_FUZZ_TARGETS ply pcd stl obj rig manifest sequence mat npy)
add_custom_target(inspect3d_fuzz)
foreach(name IN LISTS INSPECT3D_FUZZ_TARGETS)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE inspect3d_fuzz_common)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${INSPECT3D_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  add_dependencies(inspect3d_fuzz fuzz_${name})
endforeach()
target_sources(fuzz_obj PRIVATE $<TARGET_OBJECTS:inspect3d_fuzz_tinyobj>)
