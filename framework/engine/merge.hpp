// Combining the stores of a job array's shards (`poltrack run --shard I/N`) into the
// store of the whole run (`poltrack merge`). The merged store holds every shard's rows
// as stored (checksums included) and the sums of their histograms, so its exports
// equal a single run's byte for byte.
#pragma once

#include <filesystem>
#include <vector>

#include "framework/config/config.hpp"
#include "framework/engine/store.hpp"

namespace poltrack {

// A shard to merge: its folder and what its store says of itself.
struct ShardStore {
  std::filesystem::path dir;
  StoreHeader header;
};

// Reads each folder's store header and checks that together they are shards 1..N of
// one run of this build: each a shard (not a whole run), all of one configuration
// and build, each index once (two folders of one shard overlap), none missing (the
// message names which). Returns them ordered by shard index. Every refusal is a
// failed_precondition (exit 2) naming the folders; nothing is written.
std::vector<ShardStore> check_shard_set(const std::vector<std::filesystem::path>& dirs);

// Checks each shard's store as a resume would (its folder locked meanwhile) and refuses
// it unless it holds exactly its share of the trials and traces; an unfinished shard
// names the command that finishes it. Nothing is written.
void check_shards(const ExperimentConfig& cfg, const std::vector<ShardStore>& shards);

// Adds each shard's trials to `merged` (a whole-run store of cfg, empty) and copies its
// traces into `out`, one shard at a time, each folder locked while it is read. The
// traces written are added to `written`, for a caller that must take them back. Returns
// the trials merged.
std::int64_t merge_shards(const ExperimentConfig& cfg, const std::vector<ShardStore>& shards, ResultStore& merged,
                          const std::filesystem::path& out, std::vector<std::filesystem::path>& written);

}  // namespace poltrack
