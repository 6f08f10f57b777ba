// Loading OctoMaps: good files load, bad ones give a clear error naming the
// file, never a crash or a hang.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include "incline/mapping/octree_io.hpp"
#include "test_maps.hpp"

namespace incline::mapping {

using raycast::add_box;
using raycast::finish_tree;
namespace {

namespace fs = std::filesystem;

class OctreeIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("incline_octree_io_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    tree_ = incline::testing::tree_with([](octomap::OcTree& t) {
      add_box(t, {0.0, 0.0, 0.0}, {1.6, 1.6, 1.6});
      add_box(t, {2.0, -1.0, 0.0}, {2.3, 1.0, 1.0});
    });
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write_full(const std::string& name) const {
    const fs::path p = dir_ / name;
    EXPECT_TRUE(tree_->write(p.string()));
    return p;
  }
  fs::path write_binary(const std::string& name) const {
    const fs::path p = dir_ / name;
    EXPECT_TRUE(tree_->writeBinaryConst(p.string()));
    return p;
  }
  fs::path write_text(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }
  /// Expects load_octree(p) to throw a MapError that names `file` and says `what`.
  static void expect_error(const fs::path& p, const std::string& what, const fs::path& file = {}) {
    try {
      (void)load_octree(p);
      ADD_FAILURE() << "expected an error loading " << p;
    } catch (const MapError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find((file.empty() ? p : file).string()), std::string::npos) << msg;
      EXPECT_NE(msg.find(what), std::string::npos) << msg;
    }
  }

  fs::path dir_;
  std::unique_ptr<octomap::OcTree> tree_;
};

std::size_t leaves(const octomap::OcTree& t) {
  std::size_t n = 0;
  for (auto it = t.begin_leafs(); it != t.end_leafs(); ++it) n += t.isNodeOccupied(*it) ? 1 : 0;
  return n;
}

TEST_F(OctreeIo, LoadsFullAndBinaryFilesAndYaml) {
  const auto full = load_octree(write_full("map.ot"));
  EXPECT_EQ(full->size(), tree_->size());
  EXPECT_EQ(leaves(*full), leaves(*tree_));
  EXPECT_DOUBLE_EQ(full->getResolution(), 0.1);
  const auto binary = load_octree(write_binary("map.bt"));
  EXPECT_EQ(leaves(*binary), leaves(*tree_));
  write_full("octo.ot");
  const auto via_yaml =
      load_octree(write_text("map.yaml", "resolution: 0.1\noctomap_file: octo.ot\n"));
  EXPECT_EQ(leaves(*via_yaml), leaves(*tree_));
}

TEST_F(OctreeIo, MissingFile) { expect_error(dir_ / "nope.ot", "file not found"); }

TEST_F(OctreeIo, NotAnOctomap) {
  expect_error(write_text("junk.ot", "P5\n10 10\n255\n"), "not an OctoMap file");
  expect_error(write_text("empty.ot", ""), "empty file");
}

TEST_F(OctreeIo, TruncatedFullTree) {
  const std::string bytes = slurp(write_full("good.ot"));
  for (const std::size_t keep : {bytes.size() - 1, bytes.size() - 7, bytes.size() / 2}) {
    const fs::path p = write_text("cut.ot", bytes.substr(0, keep));
    expect_error(p, "truncated");
  }
  // Cut inside the header.
  expect_error(write_text("cut_header.ot", bytes.substr(0, 40)), "truncated");
}

TEST_F(OctreeIo, TruncatedBinaryTree) {
  const std::string bytes = slurp(write_binary("good.bt"));
  expect_error(write_text("cut.bt", bytes.substr(0, bytes.size() - 3)), "truncated");
}

TEST_F(OctreeIo, CorruptNodeData) {
  std::string bytes = slurp(write_full("good.ot"));
  const std::size_t data = bytes.find("data\n") + 5;
  // Every node claims all eight children: the tree would be deeper than 16.
  for (std::size_t i = data + 4; i < bytes.size(); i += 5) bytes[i] = static_cast<char>(0xFF);
  const fs::path p = write_text("deep.ot", bytes);
  try {
    (void)load_octree(p);
    FAIL() << "expected an error";
  } catch (const MapError& e) {
    const std::string msg = e.what();
    EXPECT_TRUE(msg.find("corrupt") != std::string::npos ||
                msg.find("truncated") != std::string::npos)
        << msg;
  }
  // A NaN occupancy value.
  std::string nan_bytes = slurp(write_full("good2.ot"));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(&nan_bytes[nan_bytes.find("data\n") + 5], &nan, sizeof(float));
  expect_error(write_text("nan.ot", nan_bytes), "non-finite");
}

TEST_F(OctreeIo, CorruptHeader) {
  std::string bytes = slurp(write_full("good.ot"));
  const std::size_t at = bytes.find("size ");
  const std::string bad_size =
      bytes.substr(0, at) + "size 7\n" + bytes.substr(bytes.find('\n', at) + 1);
  expect_error(write_text("size.ot", bad_size), "the header says 7 nodes");
  const std::size_t r = bytes.find("res ");
  const std::string bad_res =
      bytes.substr(0, r) + "res -0.1\n" + bytes.substr(bytes.find('\n', r) + 1);
  expect_error(write_text("res.ot", bad_res), "bad 'res'");
  // Finite and positive, but no map: 1e-300 m put every voxel at the origin
  // (accepted, rays through nothing), 1e300 m overflowed OctoMap's keys.
  for (const char* res : {"res 1e-300\n", "res 1e300\n"}) {
    const std::string implausible =
        bytes.substr(0, r) + res + bytes.substr(bytes.find('\n', r) + 1);
    expect_error(write_text("implausible.ot", implausible), "is outside [0.001, 100] m");
  }
  // The binary format too (found by fuzz_map_file: OctoMap printed "Tree size
  // mismatch" on stderr before the load failed without a word of ours).
  std::string bin = slurp(write_binary("good.bt"));
  const std::size_t b = bin.find("size ");
  const std::string bad_bin = bin.substr(0, b) + "size 7\n" + bin.substr(bin.find('\n', b) + 1);
  expect_error(write_text("size.bt", bad_bin), "the header says 7 nodes");
}

TEST_F(OctreeIo, NotAnOcTree) {
  octomap::ColorOcTree color(0.1);
  color.updateNode(octomap::point3d(0.05F, 0.05F, 0.05F), true);
  const fs::path p = dir_ / "color.ot";
  ASSERT_TRUE(color.write(p.string()));
  expect_error(p, "holds a 'ColorOcTree', not an OcTree");
}

TEST_F(OctreeIo, EmptyTree) {
  const octomap::OcTree empty(0.1);
  const fs::path p = dir_ / "empty_tree.ot";
  ASSERT_TRUE(empty.write(p.string()));
  expect_error(p, "empty tree");
}

TEST_F(OctreeIo, YamlWithoutOctomapFile) {
  const fs::path p = write_text("no_octo.yaml", "image: map.pgm\nresolution: 0.1\n");
  expect_error(p, "missing key 'octomap_file'");
}

TEST_F(OctreeIo, YamlNamingAMissingOctomap) {
  const fs::path p = write_text("gone.yaml", "octomap_file: gone_octo.ot\n");
  expect_error(p, "gone_octo.ot");
}

TEST_F(OctreeIo, YamlThatDoesNotParse) {
  expect_error(write_text("bad.yaml", "octomap_file: [unclosed\n"), "invalid YAML");
  expect_error(write_text("list.yaml", "- a\n- b\n"), "not a map YAML");
}

}  // namespace
}  // namespace incline::mapping
