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
};

// A point to add; the store decides whether `job` is inserted or an existing job reused.
struct NewSweepPoint {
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
};

struct SweepCreateResult {
  Sweep sweep;
  bool created = true;  // false: the idempotency key was used before, `sweep` is the first one
  int jobs_created = 0; // new jobs inserted (points minus reused ones)
};

}  // namespace lfdem::store
