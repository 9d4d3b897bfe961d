#pragma once
// A campaign split into shards that run anywhere (a Slurm array task each, docs/OPERATIONS.md)
// and merge into exactly the sweep one machine would have flown. A shard K of N flies the draws
// whose index i has i % N == K, of both streams, with the seeds unchanged (a draw depends only
// on the base seed, its stream and its index: Envelope.hpp), and writes a shard file: the
// campaign's identity, then every draw's inputs and outcomes, each number in 17 significant
// digits so that it reads back bit for bit. The merge refuses shards of different campaigns, a
// shard twice or missing, an incomplete file, and a draw whose inputs this build would not draw
// (naming the file), and returns the SweepResult whose tables and figures are the unsharded
// run's.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "tools/montecarlo/Sweep.hpp"

namespace qrecover::montecarlo {

/// "K/N" with 0 <= K < N; nullopt otherwise.
std::optional<Shard> parseShard(std::string_view text);

/// What makes shards parts of one campaign: every field must agree.
struct Campaign {
  std::uint64_t seed = 1;
  std::size_t runs = 0;
  std::size_t free_air_runs = 0;
  std::string vehicle;           ///< "imperfect" or "nominal": the ranges drawn
  std::string config_hash;       ///< fnv1a64 of the shipped config the runs fly
  std::string guard_table_hash;  ///< fnv1a64 of its guard table
  std::string version;           ///< the program's version and commit
  bool operator==(const Campaign&) const = default;
};

/// The campaign of a sweep spec from this build (the shipped config and table it flies).
Campaign campaignOf(const SweepSpec& spec, bool nominal);

/// The ranges a campaign's vehicle names.
EnvelopeRanges rangesOf(const Campaign& campaign);

/// The shard file's text for `sweep` (runSweep with spec.shard = shard).
std::string formatShard(const Campaign& campaign, const Shard& shard, const SweepResult& sweep);

/// One shard file read back; throws std::runtime_error naming the file and the line.
struct ShardFile {
  std::filesystem::path path;
  Campaign campaign;
  Shard shard;
  SweepResult sweep;  ///< the samples hold only their index until the merge draws them
  /// Each draw's inputs as written, by index: the merge compares them with what it draws.
  std::map<std::size_t, std::string> collision_inputs;
  std::map<std::size_t, std::string> free_air_inputs;
};
ShardFile readShard(const std::filesystem::path& path);

/// The campaign's sweep from all of its shards, by draw index; throws std::runtime_error naming
/// what is wrong (another campaign, a shard twice or missing, a draw not this build's).
SweepResult mergeShards(const std::vector<ShardFile>& shards);

}  // namespace qrecover::montecarlo
