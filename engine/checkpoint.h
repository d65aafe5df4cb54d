// Checkpoints: a Simulation saved whole, so that a run resumed from one is
// bit-identical to the run that was never interrupted.
//
// Bit-identical means every number that a later step reads is restored
// exactly, not rebuilt: the parameters with their live changes, the wall
// geometry and where it is moving to, the wall grains and their velocities,
// the grains in their slot order (slot order decides the order of the force
// sums), the Verlet list with its springs (its transposed index and entry
// data follow from the rows and the grains), the springs saved for the next
// build, and every counter (steps, removed, re-insertion
// draws, builds since the last sort, wall motion since the last build).
// Scratch that each step rebuilds before reading it is not saved. Observers
// (the measurements) are not part of a Simulation and not in the file: the
// measurements of a resumed run cover the resumed part.
//
// Format, version kCheckpointVersion, little-endian (docs/checkpoints.md):
//   header   "HOPPERCK", u32 version, u32 byte-order mark 0x01020304,
//            u64 payload bytes, u64 number of records          (32 bytes)
//   payload  records: u16 name length, name, u8 element type,
//            u64 element count, the elements' bytes
//   trailer  u64 FNV-1a 64 of header and payload
// Records are named ("grains.x", "param.contact.mu"), so that a reader
// names what is missing, unknown or inconsistent. A file is refused, with a
// message naming it and what is wrong, when it is truncated, longer than
// its header says, of another version or byte order, fails its checksum,
// lacks a record, holds one it does not know, or holds values that break
// the engine's invariants (array lengths, list indices, ids, ranges, finite
// numbers): a refused file never yields a Simulation.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "engine/params.h"

namespace hopper {

class Simulation;

constexpr uint32_t kCheckpointVersion = 2;
constexpr char kCheckpointMagic[8] = {'H', 'O', 'P', 'P', 'E', 'R', 'C', 'K'};
constexpr size_t kCheckpointHeaderBytes = 32;
constexpr size_t kCheckpointTrailerBytes = 8;

// A checkpoint that cannot be used: bad input, exit code 2.
struct CheckpointError : ParamError {
  using ParamError::ParamError;
};

// The checkpoint of `sim` at its current step boundary; `note` is carried
// along untouched (the command line stores how the run was started).
std::string checkpoint_bytes(const Simulation& sim, const std::string& note = "");

struct RestoredRun {
  std::unique_ptr<Simulation> sim;
  std::string note;
};

// Restores a Simulation from checkpoint bytes; `source` names the file in
// messages; threads > 0 replaces run.threads (results do not depend on it).
// Throws CheckpointError.
RestoredRun restore_checkpoint(std::string_view bytes, const std::string& source,
                               int64_t threads = 0);

// Reads and restores a checkpoint file: a regular file, read whole, of at
// most `max_bytes` (0: no limit but the machine's memory). Throws
// CheckpointError.
RestoredRun load_checkpoint_file(const std::string& path, int64_t threads = 0,
                                 uint64_t max_bytes = 0);

// FNV-1a 64 of `n` bytes, continuing from `h` (the checkpoint's checksum)
uint64_t fnv1a64(const void* data, size_t n, uint64_t h = 0xcbf29ce484222325ull);

}  // namespace hopper
