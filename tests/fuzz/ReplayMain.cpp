// A main() for fuzz targets in the normal build (without libFuzzer).
//
//   segue_fuzz_<target> FILE|DIR ...                         replay: every input once (ctest label fuzz)
//   segue_fuzz_<target> --mutate N [--seed S] FILE|DIR ...   a short mutation session: N inputs made by
//                                                            mutating the given seeds (bit flips, byte
//                                                            runs, inserts, deletes, splices, interesting
//                                                            values, tokens of the target's grammar)
//
// The mutation session is deterministic for a seed, so a failure found in CI is reproduced by the same
// command; each input is written to fuzz-crash-<target>-<seed>.bin before it runs, so a
// crash leaves it behind (a target reports a defect by crashing or by a sanitizer report). The deep
// sessions use libFuzzer (clang, -DSEGUE_FUZZ=ON; docs/reliability.md).
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace {

using Bytes = std::vector<uint8_t>;

// splitmix64: a small, well-mixed, seedable generator of our own.
struct Random {
    uint64_t state;
    uint64_t next() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return z ^ (z >> 31);
    }
    size_t below(size_t n) { return n == 0 ? 0 : size_t(next() % n); }
};

// Tokens that reach deeper into the parsers than random bytes do: JSON structure and numbers at the
// edges of ranges, and the chunk ids of RIFF/AIFF files.
const char* const kTokens[] = {
    "{",     "}",    "[",           "]",     ",",      ":",    "\"",     "null",       "true",
    "false", "-1",   "0",           "1e308", "-1e308", "NaN",  "1e-320", "4294967296", "9223372036854775807",
    "-0",    "0.5",  "\"\\u0000\"", "RIFF",  "WAVE",   "fmt ", "data",   "acid",       "smpl",
    "FORM",  "AIFF", "basc"};

void mutate(Bytes& b, Random& rng, const std::vector<Bytes>& seeds) {
    const int rounds = 1 + int(rng.below(4));
    for (int r = 0; r < rounds; ++r) {
        switch (rng.below(8)) {
        case 0: // flip a bit
            if (!b.empty()) b[rng.below(b.size())] ^= uint8_t(1u << rng.below(8));
            break;
        case 1: // a random byte
            if (!b.empty()) b[rng.below(b.size())] = uint8_t(rng.next());
            break;
        case 2: { // an interesting value (little endian), at a random place
            static const uint32_t values[] = {0,           1,      0x7F,   0x80,       0xFF,
                                              0x7FFF,      0x8000, 0xFFFF, 0x7FFFFFFF, 0x80000000u,
                                              0xFFFFFFFFu, 44100,  48000,  192000};
            const uint32_t v = values[rng.below(std::size(values))];
            if (b.size() >= 4) std::memcpy(&b[rng.below(b.size() - 3)], &v, 4);
            break;
        }
        case 3: { // delete a run
            if (b.empty()) break;
            const size_t at = rng.below(b.size());
            const size_t n = std::min(b.size() - at, 1 + rng.below(64));
            b.erase(b.begin() + long(at), b.begin() + long(at + n));
            break;
        }
        case 4: { // duplicate a run
            if (b.empty() || b.size() > (1u << 20)) break;
            const size_t at = rng.below(b.size());
            const size_t n = std::min(b.size() - at, 1 + rng.below(64));
            const Bytes run(b.begin() + long(at), b.begin() + long(at + n));
            b.insert(b.begin() + long(rng.below(b.size() + 1)), run.begin(), run.end());
            break;
        }
        case 5: { // insert a token
            const char* token = kTokens[rng.below(std::size(kTokens))];
            b.insert(b.begin() + long(rng.below(b.size() + 1)), token, token + std::strlen(token));
            break;
        }
        case 6: { // splice with another seed
            const Bytes& other = seeds[rng.below(seeds.size())];
            if (other.empty()) break;
            const size_t cut = rng.below(b.size() + 1);
            const size_t from = rng.below(other.size());
            b.resize(cut);
            b.insert(b.end(), other.begin() + long(from), other.end());
            break;
        }
        default: // truncate
            if (!b.empty()) b.resize(rng.below(b.size()));
            break;
        }
    }
}

} // namespace

int main(int argc, char** argv) {
    long mutations = 0;
    uint64_t seed = 1;
    std::vector<std::filesystem::path> files;
    for (int i = 1; i < argc; ++i) {
        const std::string arg = argv[i];
        if (arg == "--mutate" && i + 1 < argc) {
            mutations = std::strtol(argv[++i], nullptr, 10);
        } else if (arg == "--seed" && i + 1 < argc) {
            seed = std::strtoull(argv[++i], nullptr, 10);
        } else if (std::filesystem::is_directory(arg)) {
            for (const auto& entry : std::filesystem::directory_iterator(arg))
                if (entry.is_regular_file()) files.push_back(entry.path());
        } else {
            files.emplace_back(arg);
        }
    }
    std::sort(files.begin(), files.end()); // directory order is not stable; sessions must be
    std::vector<Bytes> seeds;
    for (const auto& file : files) {
        std::ifstream in(file, std::ios::binary);
        if (!in) {
            std::fprintf(stderr, "%s: cannot open\n", file.c_str());
            return 2;
        }
        seeds.emplace_back((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        LLVMFuzzerTestOneInput(seeds.back().data(), seeds.back().size());
    }
    if (seeds.empty()) {
        std::fprintf(stderr, "no inputs\n");
        return 1;
    }
    std::printf("replayed %zu inputs\n", seeds.size());
    if (mutations <= 0) return 0;

    const std::string target = std::filesystem::path(argv[0]).filename().string();
    Random rng{seed};
    for (long n = 0; n < mutations; ++n) {
        Bytes input = seeds[rng.below(seeds.size())];
        mutate(input, rng, seeds);
        // Kept on disk while it runs: a crash leaves the reproducer behind; removed when it passes.
        const std::string crashFile = "fuzz-crash-" + target + "-" + std::to_string(seed) + ".bin";
        std::ofstream(crashFile, std::ios::binary | std::ios::trunc)
            .write(reinterpret_cast<const char*>(input.data()), std::streamsize(input.size()));
        LLVMFuzzerTestOneInput(input.data(), input.size());
        if (n + 1 == mutations) std::filesystem::remove(crashFile);
    }
    std::printf("mutated %ld inputs (seed %llu): no crash, no sanitizer report\n", mutations,
                (unsigned long long)seed);
    return 0;
}
