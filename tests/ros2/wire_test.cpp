// ROS 2 Humble wire format (idl/ros2) against an implementation CMAP did not write: every
// message type is filled with a distinct value in every field, serialised by the
// fastddsgen code as a DataWriter would (CDR, little-endian, 4-byte encapsulation), and
// decoded by Foxglove's serialiser with the official definitions (wire_codec.mjs); and the
// reverse, Foxglove's bytes decoded by CMAP. Every field is compared. Fails, never skips,
// when node or the npm packages (scripts/deps.sh) are missing.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "ros2/wire_samples.h"
#include "test_paths.h"

namespace cmap {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using ros2_test::WireCase;

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteBytes(const fs::path& path, const std::vector<char>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

// Runs `command` with its output in `log`; the exit code, or -1 when it could not run.
int RunShell(const std::string& command, const fs::path& log) {
  const int status = std::system((command + " > " + log.string() + " 2>&1").c_str());
  return (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
}

// Both directions for every case, once: the node runs are the slow part (~0.3 s each).
class Ros2Wire : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new cmap::testing::ScratchDir("ros2_wire");
    for (const WireCase& c : ros2_test::AllWireCases()) {
      WriteBytes(Dir() / (c.stem + ".cmap.cdr"), c.cmap_bytes);
      std::ofstream(Dir() / (c.stem + ".expected.json")) << c.expected.dump();
    }
    const fs::path script = cmap::testing::SourceDir() / "tests/ros2/wire_codec.mjs";
    for (const char* mode : {"decode", "encode"}) {
      const fs::path log = Dir() / (std::string(mode) + ".log");
      const int code = RunShell("node " + script.string() + " " + mode + " " + Dir().string(), log);
      node_errors_[mode] = code == 0 ? ""
                                     : "node wire_codec.mjs " + std::string(mode) + " exited " +
                                           std::to_string(code) + ": " + ReadText(log);
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  static const fs::path& Dir() { return dir_->path(); }

  static void ExpectNodeRan(const char* mode) {
    ASSERT_TRUE(fs::exists(cmap::testing::SourceDir() /
                           "tests/ros2/node_modules/@foxglove/rosmsg2-serialization"))
        << "@foxglove/rosmsg2-serialization is not installed: run scripts/deps.sh";
    ASSERT_EQ(node_errors_[mode], "");
  }

  static cmap::testing::ScratchDir* dir_;
  static std::map<std::string, std::string> node_errors_;
};
cmap::testing::ScratchDir* Ros2Wire::dir_ = nullptr;
std::map<std::string, std::string> Ros2Wire::node_errors_;

TEST_F(Ros2Wire, FoxgloveDecodesEveryFieldCmapSerialised) {
  ASSERT_NO_FATAL_FAILURE(ExpectNodeRan("decode"));
  for (const WireCase& c : ros2_test::AllWireCases()) {
    SCOPED_TRACE(c.stem);
    const json decoded = json::parse(ReadText(Dir() / (c.stem + ".node.json")));
    EXPECT_EQ(decoded["message"], c.expected)
        << "differences: " << json::diff(c.expected, decoded["message"]);
    EXPECT_FALSE(decoded["trailing_bytes"].get<bool>())
        << "CMAP's bytes are longer than ROS 2's layout";
    EXPECT_EQ(decoded["bytes_read"].get<std::size_t>(), c.cmap_bytes.size());
  }
}

TEST_F(Ros2Wire, CmapDecodesEveryFieldFoxgloveSerialised) {
  ASSERT_NO_FATAL_FAILURE(ExpectNodeRan("encode"));
  for (const WireCase& c : ros2_test::AllWireCases()) {
    SCOPED_TRACE(c.stem);
    const std::string bytes = ReadText(Dir() / (c.stem + ".node.cdr"));
    const auto decoded = c.decode(std::vector<char>(bytes.begin(), bytes.end()));
    ASSERT_TRUE(decoded.has_value()) << "CMAP's generated code cannot deserialise Foxglove's bytes";
    EXPECT_EQ(*decoded, c.expected) << "differences: " << json::diff(c.expected, *decoded);
    EXPECT_EQ(bytes.size(), c.cmap_bytes.size()) << "the two serialisers disagree on the length";
  }
}

// ROS 2 matches topics by type name: pkg::msg::dds_::Type_ (fastddsgen -typeros2).
TEST(Ros2WireNames, EveryTypeHasItsRos2DdsName) {
  for (const WireCase& c : ros2_test::AllWireCases()) {
    const std::string pkg = c.stem.substr(0, c.stem.find('.'));
    const std::string type = c.stem.substr(c.stem.find('.') + 1);
    EXPECT_EQ(c.dds_type_name, pkg + "::msg::dds_::" + type + "_");
  }
}

// Every struct of idl/ros2 has a case here, so a type added there cannot go untested.
TEST(Ros2WireNames, EveryIdlStructIsCovered) {
  std::set<std::string> in_idl;
  const std::regex module_re(R"(module\s+(\w+)\s*\{\s*module\s+msg)"),
      struct_re(R"(struct\s+(\w+)\s*\{)");
  for (const auto& entry : fs::directory_iterator(cmap::testing::SourceDir() / "idl/ros2")) {
    const std::string text = ReadText(entry.path());
    std::smatch module;
    ASSERT_TRUE(std::regex_search(text, module, module_re)) << entry.path();
    for (std::sregex_iterator it(text.begin(), text.end(), struct_re), end; it != end; ++it) {
      in_idl.insert(module[1].str() + "." + (*it)[1].str());
    }
  }
  std::set<std::string> covered;
  for (const WireCase& c : ros2_test::AllWireCases()) covered.insert(c.stem);
  EXPECT_EQ(covered, in_idl);
  EXPECT_EQ(in_idl.size(), 20u);
}

}  // namespace
}  // namespace cmap
