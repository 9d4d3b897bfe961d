// A campaign in shards (tools/montecarlo/Shard.hpp): four shards of a small sweep, each flown
// on its own and written to its file, merge into exactly the sweep flown in one run (every
// outcome equal, the same tables); and the merge refuses, naming it, a shard missing or twice,
// a shard of another campaign, an unfinished file and a draw this build would not draw.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "tools/montecarlo/Shard.hpp"
#include "tools/montecarlo/Summary.hpp"

namespace qrecover::montecarlo {
namespace {

namespace fs = std::filesystem;

// Small, since ctest runs every test of the suite in a process of its own, each flying it: four
// shards of one hit each, two of them with a free-air run and two without.
SweepSpec smallCampaign() {
  SweepSpec spec;
  spec.seed = 7;
  spec.runs = 4;
  spec.free_air_runs = 2;
  spec.threads = 2;
  return spec;
}

class Shards : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() /
                        ("qrecover-shard-test-" + std::to_string(::getpid())));
    fs::create_directories(*dir_);
    whole_ = new SweepResult(runSweep(smallCampaign()));
    for (std::size_t k = 0; k < 4; ++k) {
      SweepSpec spec = smallCampaign();
      spec.shard = {.index = k, .count = 4};
      const fs::path path = *dir_ / ("shard-" + std::to_string(k));
      std::ofstream(path) << formatShard(campaignOf(spec, false), spec.shard, runSweep(spec));
    }
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete whole_;
    delete dir_;
  }
  static fs::path shardPath(std::size_t k) { return *dir_ / ("shard-" + std::to_string(k)); }
  static std::vector<ShardFile> read(const std::vector<fs::path>& paths) {
    std::vector<ShardFile> files;
    for (const fs::path& p : paths) {
      files.push_back(readShard(p));
    }
    return files;
  }
  /// shard k's file with `from` replaced by `to` in it, under another name.
  static fs::path edited(std::size_t k, const std::string& from, const std::string& to) {
    std::ifstream in(shardPath(k));
    std::stringstream text;
    text << in.rdbuf();
    std::string s = text.str();
    const std::size_t at = s.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    s.replace(at, from.size(), to);
    const fs::path path = *dir_ / ("edited-" + std::to_string(k));
    std::ofstream(path) << s;
    return path;
  }
  static std::string refusal(const std::vector<fs::path>& paths) {
    try {
      mergeShards(read(paths));
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(merged)";
  }
  static fs::path* dir_;
  static SweepResult* whole_;
};

fs::path* Shards::dir_ = nullptr;
SweepResult* Shards::whole_ = nullptr;

TEST_F(Shards, FourShardsMergeIntoTheUnshardedRunExactly) {
  const SweepResult merged =
      mergeShards(read({shardPath(2), shardPath(0), shardPath(3), shardPath(1)}));
  ASSERT_EQ(merged.collisions.size(), whole_->collisions.size());
  ASSERT_EQ(merged.free_air.size(), whole_->free_air.size());
  for (std::size_t i = 0; i < merged.collisions.size(); ++i) {
    EXPECT_EQ(merged.collisions[i].sample.index, i);
    EXPECT_EQ(merged.collisions[i].sample.speed_m_s, whole_->collisions[i].sample.speed_m_s);
    EXPECT_TRUE(merged.collisions[i].recovery == whole_->collisions[i].recovery) << i;
    EXPECT_TRUE(merged.collisions[i].baseline == whole_->collisions[i].baseline) << i;
  }
  for (std::size_t i = 0; i < merged.free_air.size(); ++i) {
    EXPECT_TRUE(merged.free_air[i].result == whole_->free_air[i].result) << i;
  }
  EXPECT_EQ(formatText(summarise(merged)), formatText(summarise(*whole_)));
  EXPECT_EQ(formatMarkdown(summarise(merged)), formatMarkdown(summarise(*whole_)));
}

TEST_F(Shards, AMissingShardIsNamed) {
  EXPECT_EQ(refusal({shardPath(0), shardPath(1), shardPath(3)}), "shard 2/4 is missing");
}

TEST_F(Shards, AShardTwiceIsNamed) {
  const std::string why = refusal({shardPath(0), shardPath(1), shardPath(1), shardPath(3)});
  EXPECT_NE(why.find("are both shard 1/4"), std::string::npos) << why;
}

TEST_F(Shards, AShardOfAnotherCampaignIsRefusedWithTheKeyThatDiffers) {
  const fs::path other = edited(3, "campaign seed 7", "campaign seed 8");
  const std::string why = refusal({shardPath(0), shardPath(1), shardPath(2), other});
  EXPECT_NE(why.find(other.string() + " is of another campaign"), std::string::npos) << why;
  EXPECT_NE(why.find("seed 7 against 8"), std::string::npos) << why;
  const fs::path config = edited(1, "campaign config fnv1a64:", "campaign config fnv1a64:0");
  EXPECT_NE(refusal({shardPath(0), config, shardPath(2), shardPath(3)}).find("config"),
            std::string::npos);
}

TEST_F(Shards, AnUnfinishedShardIsRefused) {
  const fs::path cut = edited(2, "\nend ", "\nXend ");
  const std::string why = refusal({shardPath(0), shardPath(1), cut, shardPath(3)});
  EXPECT_NE(why.find(cut.string()), std::string::npos) << why;
}

TEST_F(Shards, ADrawWithOtherInputsIsRefused) {
  // Draw 1's speed, as another build's draw code could have made it.
  const SweepResult& w = *whole_;
  std::ostringstream speed;
  speed.precision(17);
  speed << w.collisions[1].sample.speed_m_s;
  const fs::path other = edited(1, "c 1 in " + speed.str(), "c 1 in 9");
  const std::string why = refusal({shardPath(0), other, shardPath(2), shardPath(3)});
  EXPECT_NE(why.find("draw 1 was flown with other inputs"), std::string::npos) << why;
}

TEST(ShardSpec, ParsesKOfNOnly) {
  EXPECT_EQ(parseShard("3/4"), (Shard{.index = 3, .count = 4}));
  for (const char* bad : {"4/4", "1/0", "-1/4", "1/", "/4", "1 /4", "a/b", "3"}) {
    EXPECT_FALSE(parseShard(bad).has_value()) << bad;
  }
}

}  // namespace
}  // namespace qrecover::montecarlo
