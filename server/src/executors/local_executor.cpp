// The local executor: today's worker threads (worker_pool.cpp), behind the Executor interface.
#include "lfdem/server/executor.hpp"

namespace lfdem::server {
namespace {

class LocalExecutor : public Executor {
 public:
  LocalExecutor(RunnerContext ctx, int workers) : ctx_(ctx), pool_(ctx, workers) {}
  const char* name() const override { return "local"; }
  Done start() override {
    auto orphans = ctx_.store->requeue_orphans();
    if (!orphans.ok()) return Problem::internal("requeue: " + orphans.status().to_string());
    for (const auto& id : orphans.value()) ctx_.log("requeued job " + id + " left running");
    pool_.start();
    return done();
  }
  void stop() override { pool_.stop_and_join(); }
  int capacity() const override { return pool_.size(); }

 private:
  RunnerContext ctx_;
  WorkerPool pool_;
};

}  // namespace

const std::vector<std::string>& executor_names() {
  static const std::vector<std::string> kNames = {"local", "slurm"};
  return kNames;
}

std::unique_ptr<Executor> make_local_executor(RunnerContext ctx, int workers) {
  return std::make_unique<LocalExecutor>(std::move(ctx), workers);
}

}  // namespace lfdem::server
