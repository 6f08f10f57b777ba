#pragma once
// The two storage formats behind open_storage (rosbag.hpp).

#include <filesystem>
#include <memory>

#include "incline/eval/rosbag.hpp"

namespace incline::eval::ros {

std::unique_ptr<BagStorage> open_sqlite_storage(const std::filesystem::path& file);
std::unique_ptr<BagStorage> open_mcap_storage(const std::filesystem::path& file);

}  // namespace incline::eval::ros
