// The plain records of a sweep as the job store keeps them (the JobStore methods that read and
// write them are in job_store.hpp). A sweep is a named set of points; each point is one set of
// axis values and one replica, served by one job. Plain data; JSON members are stored as text
// and interpreted by server/ (the store only compares them as canonical text).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace lfdem::store {

// The most points a sweep may hold, over its creation and every later addition (the store
// refuses more with kConflict): each point is a job, and a sweep's document lists them all.
inline constexpr int kMaxPointsPerSweep = 10000;
// Points inserted per write transaction: large sweeps are stored in several transactions so
// that none holds SQLite's write lock for long (other submits wait on it, then fail with 503).
inline constexpr int kSweepPointsPerTransaction = 100;

struct SweepPoint {
  int index = 0;                     // 0, 1, ... in creation order, never reused in a sweep
  std::string values;                // JSON object {"<axis path>": value}, key-sorted compact
  int replica = 0;                   // 0 .. replicas-1 (generator seed = base seed + replica)
  std::string job_id;                // the job that serves the point
  bool reused = false;               // the job existed before the point (same spec hash)
  std::optional<std::string> error;  // recorded on the point itself (server/ adds the job's)
};

// A ramp: the sweep's points along one axis run one after another, each from the previous
// point's final state (configuration.from_job), the other axes' combinations in parallel.
struct SweepChain {
  std::string axis;   // the chained axis path, "control.stress"
  std::string order;  // "up", "down" or "up-down"
};

// One point of a chain. The first point of each chain is a sweep point from the start
// (state "submitted"); a later one waits until its predecessor's job completes, then gets its
// job and its sweep point at `index` ("submitted"), or is "stopped" with the reason when the
// predecessor failed, was cancelled or was itself stopped.
struct ChainLink {
  int index = 0;             // the sweep point's index (reserved while the link waits)
  std::optional<int> after;  // the index of the point it starts from; none for a first point
  int step = 0;              // position along its chain: 0, 1, ...
  std::string values;        // as SweepPoint::values
  int replica = 0;
  std::string job_spec;      // canonical spec before from_job is set (the base's configuration)
  double target_strain = 0;
  std::string job_name;
  int priority = 0;
  std::string state;         // "waiting", "submitted" or "stopped"
  std::optional<std::string> reason;  // why a link stopped
};

struct Sweep {
  std::string id;  // "s-000001", assigned in creation order, never reused
  std::string name;
  std::string mode;  // "product" or "zip"
  int replicas = 1;
  std::string base;       // the base run spec, JSON text
  std::string axes;       // JSON array [["<axis path>", [values...]], ...] in the user's order
  std::string body_hash;  // "fnv1a64:<hex>" of the canonical request body (idempotency)
  std::optional<std::string> idempotency_key;
  std::string created_at;  // ISO-8601 UTC
  std::string updated_at;  // last time points were added
  std::vector<SweepPoint> points;  // by index
  std::optional<SweepChain> chain;  // a chained sweep (ramp)
  std::vector<ChainLink> links;     // its links by index (empty without a chain)
};

// A point to add; the store decides whether `job` is inserted or an existing job reused.
struct NewSweepPoint {
  int index = -1;      // the point's index; -1: the next free one (a chain's first points set it)
  std::string values;  // as SweepPoint::values (must be canonical: equal points, equal text)
  int replica = 0;
  std::string job_spec;        // canonical run spec of the point
  double target_strain = 0;    // its total strain
  std::string job_name;        // the name a new job gets
  int priority = 0;
};

struct NewSweep {
  std::string name;
  std::string mode = "product";
  int replicas = 1;
  std::string base;
  std::string axes;
  std::string body_hash;
  std::optional<std::string> idempotency_key;
  std::vector<NewSweepPoint> points;
  std::optional<SweepChain> chain;
  std::vector<ChainLink> links;  // every link, first points included (their index in `points`)
};

struct SweepCreateResult {
  Sweep sweep;
  bool created = true;  // false: the idempotency key was used before, `sweep` is the first one
  int jobs_created = 0; // new jobs inserted (points minus reused ones)
};

}  // namespace lfdem::store
