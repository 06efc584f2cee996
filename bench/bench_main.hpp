#pragma once
// main() of the benchmarks whose inputs a peer script (scripts/*_peer.py) also needs: a flag
// --NAME_write=DIR writes them there first (and is removed before Google Benchmark parses the
// rest), so the peer runs on exactly the same data.
#include <benchmark/benchmark.h>

#include <cstring>
#include <functional>
#include <string>

namespace inspect3d::bench {

inline int main_with_inputs(int argc, char** argv, const std::string& flag,
                            const std::function<void(const char*)>& write_inputs) {
  const std::string prefix = "--" + flag + "=";
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], prefix.c_str(), prefix.size()) == 0) {
      write_inputs(argv[i] + prefix.size());
      for (int j = i; j + 1 < argc; ++j) argv[j] = argv[j + 1];
      --argc;
      --i;
    }
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace inspect3d::bench
