// tinyobjloader's implementation, compiled with the fuzzing instrumentation (see CMakeLists.txt):
// same header and configuration (float, no TINYOBJLOADER_USE_DOUBLE) as Debian's libtinyobjloader.
#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>
