// SPDX-License-Identifier: GPL-3.0-or-later
// Runs a libFuzzer harness without libFuzzer (GCC builds, ctest): every seed of a corpus directory,
// then deterministic mutations of each (byte flips, insertions, deletions, truncations, splices of
// other seeds). Usage: fuzz_X CORPUS_DIR [MUTATIONS_PER_SEED]
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

std::uint64_t next(std::uint64_t& s) {
  s ^= s << 13, s ^= s >> 7, s ^= s << 17;
  return s;
}

void run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR [MUTATIONS_PER_SEED]\n", argv[0]);
    return 2;
  }
  const int mutations = argc > 2 ? std::atoi(argv[2]) : 1000;
  std::vector<std::string> seeds;
  for (const auto& entry : std::filesystem::directory_iterator(argv[1])) {
    std::ifstream in(entry.path(), std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    seeds.push_back(bytes.str());
  }
  if (seeds.empty()) {
    std::fprintf(stderr, "%s: no seeds in %s\n", argv[0], argv[1]);
    return 1;
  }
  std::sort(seeds.begin(), seeds.end());
  std::uint64_t state = 0x9E3779B97F4A7C15ULL;
  std::size_t runs = 0;
  for (const std::string& seed : seeds) {
    run(seed), ++runs;
    for (int m = 0; m < mutations; ++m) {
      std::string s = seed;
      const int edits = 1 + int(next(state) % 8);
      for (int e = 0; e < edits; ++e) {
        const std::size_t at = s.empty() ? 0 : next(state) % s.size();
        switch (next(state) % 6) {
          case 0:
            if (!s.empty()) s[at] = char(next(state));
            break;
          case 1:
            s.insert(at, 1, char(next(state)));
            break;
          case 2:
            if (!s.empty()) s.erase(at, 1 + next(state) % 8);
            break;
          case 3:
            s.resize(at);
            break;
          case 4: {
            const std::string& other = seeds[next(state) % seeds.size()];
            if (!other.empty()) s.insert(at, other.substr(next(state) % other.size(), 16));
          } break;
          case 5: {
            static const char* const digits[] = {"0", "-1", "1e308", "nan", "4294967296", "99999999999"};
            s.insert(at, digits[next(state) % 6]);
          } break;
        }
      }
      run(s), ++runs;
    }
  }
  std::printf("%zu inputs from %zu seeds: no crash\n", runs, seeds.size());
  return 0;
}
