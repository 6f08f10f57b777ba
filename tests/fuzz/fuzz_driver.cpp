// A main for the fuzz targets where libFuzzer is not (GCC builds, CI): runs
// the target on every file named (or in the folders named), then on seeds
// drawn from the shared data (`--seeds-from DIR`: for the CDR target the
// messages of the bags in DIR, for the bag target the bag files and cuts of
// them; for the map, cloud and mesh targets DIR is the data folder: its
// maps' PGMs and OctoMaps (and a centroids and a levels file made here), its PCD clouds, or its
// worlds' meshes and small OBJ/PLY/STL ones, whole and cut; the run-folder and config targets make
// theirs in code and ignore DIR)
// and `--mutations N` deterministic mutants of each seed (bytes flipped,
// cut, inserted, sizes set to extremes). `--write-seeds DIR` writes the
// seeds as files instead, as the corpus of a libFuzzer campaign
// (bench/fuzz/run.sh). Prints the inputs run; a crash is the failure.

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#if defined(INCLINE_FUZZ_CDR)
#include "incline/eval/rosbag.hpp"
#elif defined(INCLINE_FUZZ_RUN_FOLDER)
#include "fuzz_run_folder.hpp"
#elif defined(INCLINE_FUZZ_CONFIG_FILE)
#include "fuzz_config_file.hpp"
#elif defined(INCLINE_FUZZ_MAP_FILE)
#include <Eigen/Core>

#include "incline/core/mesh.hpp"
#include "incline/mapping/map.hpp"
#include "incline/mapping/voxelise.hpp"
#endif

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;
using Bytes = std::vector<std::uint8_t>;

Bytes read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The seeds this target starts from, drawn from the bags under `dir`.
std::vector<Bytes> seeds_from(const fs::path& dir) {
  std::vector<Bytes> seeds;
#if defined(INCLINE_FUZZ_RUN_FOLDER) || defined(INCLINE_FUZZ_CONFIG_FILE)
  // Made in code (dir unused): a simulated run's files, or every preset's
  // configuration and a map's YAMLs; whole and cut.
  (void)dir;
  const fs::path scratch = fs::temp_directory_path() / "incline_fuzz_seeds";
#if defined(INCLINE_FUZZ_RUN_FOLDER)
  std::vector<Bytes> wholes;
  const incline::fuzz::RunFiles files = incline::fuzz::base_run_files(scratch);
  for (std::size_t k = 0; k < files.size(); ++k) {
    Bytes b{static_cast<std::uint8_t>(k)};
    b.insert(b.end(), files[k].second.begin(), files[k].second.end());
    wholes.push_back(std::move(b));
  }
#else
  const std::vector<Bytes> wholes = incline::fuzz::config_seeds(scratch);
#endif
  for (const Bytes& whole : wholes) {
    seeds.push_back(whole);
    for (const std::size_t n : {std::size_t{2}, whole.size() / 2, whole.size() - 1}) {
      if (n > 1 && n < whole.size())
        seeds.emplace_back(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
    }
  }
  return seeds;
#else
  if (!fs::is_directory(dir)) return seeds;
#if defined(INCLINE_FUZZ_CDR) || defined(INCLINE_FUZZ_BAG_FILE)
  std::vector<fs::path> bags;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_directory()) bags.push_back(e.path());
  }
  std::sort(bags.begin(), bags.end());
#endif
#if defined(INCLINE_FUZZ_CDR)
  // Up to 8 messages of each decoded type, behind their selector byte.
  const std::vector<std::string> types{"sensor_msgs/msg/LaserScan", "sensor_msgs/msg/PointCloud2",
                                       "nav_msgs/msg/Odometry", "tf2_msgs/msg/TFMessage",
                                       "sensor_msgs/msg/Imu"};
  for (const fs::path& b : bags) {
    const incline::eval::ros::Bag bag = incline::eval::ros::Bag::open(b);
    std::vector<int> taken(types.size(), 0);
    bag.read([&](const incline::eval::ros::BagMessage& m) {
      const auto it = std::find(types.begin(), types.end(), bag.topics()[m.topic].type);
      if (it == types.end()) return;
      const auto k = static_cast<std::size_t>(it - types.begin());
      if (taken[k]++ >= 8) return;
      Bytes s{static_cast<std::uint8_t>(k)};
      const auto* p = reinterpret_cast<const std::uint8_t*>(m.data.data());
      s.insert(s.end(), p, p + m.data.size());
      seeds.push_back(std::move(s));
    });
  }
#elif defined(INCLINE_FUZZ_MAP_FILE) || defined(INCLINE_FUZZ_CLOUD_FILE)
    // The shared maps' images and OctoMaps, or its point clouds (dir is the
    // shared data folder), whole and cut to a few lengths.
#if defined(INCLINE_FUZZ_CLOUD_FILE)
  const std::vector<std::string> kinds{".pcd"};
#else
  const std::vector<std::string> kinds{".pgm", ".ot", ".bt"};
  {
    // A centroids file, written here (the shared data has none): a wall's.
    incline::TriangleMesh wall;
    wall.add_quad(Eigen::Vector3f(1.02F, -0.5F, 0.0F), Eigen::Vector3f(1.02F, 0.5F, 0.0F),
                  Eigen::Vector3f(1.02F, 0.5F, 0.4F), Eigen::Vector3f(1.02F, -0.5F, 0.4F));
    const fs::path scratch = fs::temp_directory_path() / "incline_fuzz_seed_centroids.bin";
    incline::mapping::save_centroids(incline::mapping::surface_centroids(wall, 0.1), 0.1, scratch);
    const Bytes whole = read_file(scratch);
    fs::remove(scratch);
    seeds.push_back(whole);
    for (const std::size_t n : {std::size_t{8}, std::size_t{24}, whole.size() - 5}) {
      seeds.emplace_back(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
    }
  }
  {
    // A levels file, written here: a deck's cells over a 64 x 64 grid's.
    incline::mapping::ElevationGrid grid;
    grid.geometry.width = grid.geometry.height = 64;
    for (std::size_t cell = 100; cell < 140; ++cell) {
      grid.more_levels.push_back({cell, 2.5F, cell % 7 == 0 ? std::int8_t{100} : std::int8_t{0}});
    }
    const fs::path scratch = fs::temp_directory_path() / "incline_fuzz_seed_levels.csv";
    incline::mapping::save_levels(grid, scratch);
    const Bytes whole = read_file(scratch);
    fs::remove(scratch);
    seeds.push_back(whole);
    seeds.emplace_back(whole.begin(),
                       whole.begin() + static_cast<std::ptrdiff_t>(whole.size() / 2));
  }
#endif
  for (const char* sub : {"maps", "real"}) {
    if (!fs::is_directory(dir / sub)) continue;
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(dir / sub)) files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files) {
      const std::string ext = f.extension().string();
      if (std::find(kinds.begin(), kinds.end(), ext) == kinds.end()) continue;
      const Bytes whole = read_file(f);
      seeds.push_back(whole);
      for (const std::size_t n : {std::size_t{40}, whole.size() / 2, whole.size() - 3}) {
        if (n < whole.size())
          seeds.emplace_back(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
      }
    }
  }
#elif defined(INCLINE_FUZZ_MESH_FILE)
  // The shared worlds' COLLADA meshes, and one small mesh of each other
  // format written here, behind the format byte; whole and cut.
  const auto with_format = [](std::uint8_t format, const std::string& text) {
    Bytes b{format};
    b.insert(b.end(), text.begin(), text.end());
    return b;
  };
  std::vector<Bytes> wholes{
      with_format(0, "v 0 0 0\nv 4 0 0\nv 0 4 1\nv 4 4 1\nf 1 2 3\nf 2 4 3\n"),
      with_format(1,
                  "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty "
                  "float y\nproperty float z\nelement face 1\nproperty list uchar int "
                  "vertex_indices\nend_header\n0 0 0\n3 0 0\n0 3 2\n3 0 1 2\n"),
      with_format(2,
                  "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 2 0 0\n"
                  "vertex 0 2 0\nendloop\nendfacet\nendsolid t\n")};
  if (fs::is_directory(dir / "worlds")) {
    for (const auto& e : fs::directory_iterator(dir / "worlds")) {
      if (e.path().extension() != ".dae") continue;
      const Bytes dae = read_file(e.path());
      Bytes b{3};
      b.insert(b.end(), dae.begin(), dae.end());
      wholes.push_back(std::move(b));
    }
  }
  if (!fs::is_directory(dir / "worlds")) return seeds;  // shared data absent: skipped
  for (const Bytes& whole : wholes) {
    seeds.push_back(whole);
    for (const std::size_t n : {std::size_t{24}, whole.size() / 2, whole.size() - 5}) {
      if (n > 1 && n < whole.size())
        seeds.emplace_back(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
    }
  }
#elif defined(INCLINE_FUZZ_BAG_FILE)
  // Each bag's storage files whole, and cut to a few lengths.
  for (const fs::path& b : bags) {
    for (const auto& e : fs::directory_iterator(b)) {
      const std::string ext = e.path().extension().string();
      if (ext != ".db3" && ext != ".mcap") continue;
      const Bytes whole = read_file(e.path());
      seeds.push_back(whole);
      for (const std::size_t n : {std::size_t{64}, whole.size() / 3, whole.size() - 9}) {
        if (n < whole.size())
          seeds.emplace_back(whole.begin(), whole.begin() + static_cast<std::ptrdiff_t>(n));
      }
    }
  }
#endif
#endif  // seeds from DIR
  return seeds;
}

/// A deterministic mutant of `seed`.
Bytes mutate(const Bytes& seed, std::mt19937_64& rng) {
  Bytes b = seed;
  if (b.empty()) return b;
  const auto pos = [&] { return static_cast<std::size_t>(rng() % b.size()); };
  switch (rng() % 4) {
    case 0:  // bytes flipped
      for (int k = 1 + static_cast<int>(rng() % 8); k > 0; --k)
        b[pos()] = static_cast<std::uint8_t>(rng());
      break;
    case 1:  // cut
      b.resize(pos());
      break;
    case 2: {  // bytes inserted
      const std::size_t at = pos();
      Bytes extra(1 + rng() % 16);
      for (auto& x : extra) x = static_cast<std::uint8_t>(rng());
      b.insert(b.begin() + static_cast<std::ptrdiff_t>(at), extra.begin(), extra.end());
      break;
    }
    default: {  // a 4- or 8-byte field set to an extreme (a length, a count)
      static constexpr std::uint64_t kExtremes[] = {0, 0xFFFFFFFFULL, 0x7FFFFFFFULL,
                                                    0xFFFFFFFFFFFFFFFFULL, 1ULL << 40};
      const std::uint64_t v = kExtremes[rng() % 5];
      const std::size_t width = rng() % 2 != 0U ? 4 : 8;
      const std::size_t at = pos();
      std::memcpy(b.data() + at, &v, std::min(width, b.size() - at));
      break;
    }
  }
  return b;
}

/// `--slow S DIR`: inputs that take over S seconds are written to DIR (a
/// hang libFuzzer would report as a timeout), and DIR/running holds the
/// input under way (the one that never returned, after a kill).
double g_slow_s = 0.0;
fs::path g_slow_dir;
std::size_t g_slow = 0;

void run(const Bytes& b) {
  if (g_slow_s > 0.0) {  // the input under way, should it never return
    fs::create_directories(g_slow_dir);
    std::ofstream(g_slow_dir / "running", std::ios::binary | std::ios::trunc)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
  }
  const auto t0 = std::chrono::steady_clock::now();
  LLVMFuzzerTestOneInput(b.data(), b.size());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (g_slow_s > 0.0 && s > g_slow_s) {
    fs::create_directories(g_slow_dir);
    const fs::path f = g_slow_dir / ("slow_" + std::to_string(g_slow++));
    std::ofstream(f, std::ios::binary)
        .write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
    std::printf("slow input (%.1f s): %s\n", s, f.c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  fs::path seeds_dir;
  fs::path write_dir;
  int mutations = 0;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--seeds-from" && i + 1 < argc) {
      seeds_dir = argv[++i];
    } else if (a == "--write-seeds" && i + 1 < argc) {
      write_dir = argv[++i];
    } else if (a == "--slow" && i + 2 < argc) {
      g_slow_s = std::atof(argv[++i]);
      g_slow_dir = argv[++i];
    } else if (a == "--mutations" && i + 1 < argc) {
      mutations = std::max(0, std::atoi(argv[++i]));
    } else {
      inputs.emplace_back(a);
    }
  }
  std::size_t runs = 0;
  for (const fs::path& p : inputs) {
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p)) {
        if (e.is_regular_file()) {
          run(read_file(e.path()));
          ++runs;
        }
      }
    } else {
      run(read_file(p));
      ++runs;
    }
  }
  if (!seeds_dir.empty()) {
    const std::vector<Bytes> seeds = seeds_from(seeds_dir);
    if (seeds.empty()) {
      std::printf("no seeds under %s (shared data absent): skipped\n", seeds_dir.c_str());
      return 77;
    }
    if (!write_dir.empty()) {
      fs::create_directories(write_dir);
      for (std::size_t i = 0; i < seeds.size(); ++i) {
        std::ofstream out(write_dir / ("seed_" + std::to_string(i)), std::ios::binary);
        out.write(reinterpret_cast<const char*>(seeds[i].data()),
                  static_cast<std::streamsize>(seeds[i].size()));
      }
      std::printf("wrote %zu seeds to %s\n", seeds.size(), write_dir.c_str());
      return 0;
    }
    std::mt19937_64 rng(20261218);
    for (const Bytes& s : seeds) {
      run(s);
      ++runs;
      for (int k = 0; k < mutations; ++k) {
        run(mutate(s, rng));
        ++runs;
      }
    }
  }
  std::printf("%zu inputs run, no crash\n", runs);
  return 0;
}
