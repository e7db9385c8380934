// Runs a fuzz target without libFuzzer: over every file of a seed folder, every
// truncation of it at 97 evenly spread lengths, and 300 seeded random mutations
// (byte flips, insertions, deletions, copies of runs); then, when a second folder is
// given (tests/fuzz/grown/<target>: the minimised corpus of the long libFuzzer runs),
// each of its files once, as it is: what the long runs reached stays covered in every
// test run. Deterministic, so a failure reproduces; exits non-zero only through a
// crash, a sanitizer report or an exception the target let escape.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

void run(const std::string& input) {
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
}

std::string mutate(std::string s, std::mt19937& rng) {
  std::uniform_int_distribution<int> kind(0, 4);
  const int edits = 1 + static_cast<int>(rng() % 8);
  for (int e = 0; e < edits; ++e) {
    const std::size_t at = s.empty() ? 0 : rng() % s.size();
    switch (kind(rng)) {
      case 0:
        if (!s.empty()) s[at] = static_cast<char>(rng());
        break;
      case 1:
        if (!s.empty()) s[at] = static_cast<char>(s[at] ^ (1 << (rng() % 8)));
        break;
      case 2: s.insert(at, 1, static_cast<char>(rng())); break;
      case 3:
        if (!s.empty()) s.erase(at, 1 + rng() % 16);
        break;
      default: {
        if (s.empty()) break;
        const std::size_t from = rng() % s.size();
        const std::size_t len = std::min<std::size_t>(1 + rng() % 64, s.size() - from);
        s.insert(at, s.substr(from, len));
      }
    }
  }
  return s;
}

}  // namespace

// The regular files of a folder, sorted (a fixed order, so a failure reproduces).
std::vector<std::filesystem::path> files_of(const std::filesystem::path& folder) {
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string contents(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

int main(int argc, char** argv) {
  if (argc != 2 && argc != 3) {
    std::fprintf(stderr, "usage: %s SEED_FOLDER [GROWN_FOLDER]\n", argv[0]);
    return 2;
  }
  if (!std::filesystem::is_directory(argv[1])) {
    std::fprintf(stderr, "%s: seed folder '%s' not found\n", argv[0], argv[1]);
    return 1;
  }
  const std::vector<std::filesystem::path> seeds = files_of(argv[1]);
  if (seeds.empty()) {
    std::fprintf(stderr, "no seed files in %s\n", argv[1]);
    return 2;
  }
  std::mt19937 rng(20261212);
  std::size_t executions = 0;
  for (const auto& path : seeds) {
    const std::string seed = contents(path);
    run(seed);
    ++executions;
    for (std::size_t k = 0; k <= 96; ++k) {
      run(seed.substr(0, seed.size() * k / 97));
      ++executions;
    }
    for (int m = 0; m < 300; ++m) {
      run(mutate(seed, rng));
      ++executions;
    }
  }
  std::size_t grown = 0;
  if (argc == 3) {
    if (!std::filesystem::is_directory(argv[2])) {
      std::fprintf(stderr, "%s: grown corpus folder '%s' not found\n", argv[0], argv[2]);
      return 1;
    }
    for (const auto& path : files_of(argv[2])) {
      run(contents(path));
      ++executions;
      ++grown;
    }
  }
  std::printf("%zu executions over %zu seeds and %zu inputs of the long runs: no crash\n", executions, seeds.size(),
              grown);
  return 0;
}
