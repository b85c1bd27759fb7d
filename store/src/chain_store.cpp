// JobStore: the chains of chained sweeps (ramps). A link waits in sweep_links until the server
// (sweep_chain.cpp) sees its predecessor's job complete; it then gets its job and its sweep
// point at its reserved index in one transaction, so that a crash leaves it either waiting
// (submitted again after a restart) or submitted, never both.
#include "job_store_internal.hpp"

namespace lfdem::store {
namespace {

const char* const kLinkColumns =
    "idx, after_idx, step, axis_values, replica, job_spec, target_strain, job_name, priority, "
    "state, reason";

// The link whose columns start at `c` (as kLinkColumns).
ChainLink row_to_link(const sql::Stmt& s, int c = 0) {
  ChainLink l;
  l.index = static_cast<int>(s.int64(c));
  if (auto a = s.opt_real(c + 1)) l.after = static_cast<int>(*a);
  l.step = static_cast<int>(s.int64(c + 2));
  l.values = s.text(c + 3);
  l.replica = static_cast<int>(s.int64(c + 4));
  l.job_spec = s.text(c + 5);
  l.target_strain = s.real(c + 6);
  l.job_name = s.text(c + 7);
  l.priority = static_cast<int>(s.int64(c + 8));
  l.state = s.text(c + 9);
  l.reason = s.opt_text(c + 10);
  return l;
}

// The link's state inside the caller's transaction ("" when there is none).
Result<std::string> link_state(sqlite3* db, const std::string& sweep_id, int index) {
  sql::Stmt q(db, "SELECT state FROM sweep_links WHERE sweep_id = ?1 AND idx = ?2");
  q.bind(1, sweep_id).bind(2, index);
  Result<bool> row = q.step();
  if (!row.ok()) return row.status();
  return *row ? q.text(0) : std::string();
}

Status require_waiting(sqlite3* db, const std::string& sweep_id, int index) {
  auto st = link_state(db, sweep_id, index);
  if (!st.ok()) return st.status();
  if (st->empty())
    return Status::not_found("sweep " + sweep_id + " has no chain link " + std::to_string(index));
  if (*st != "waiting")
    return Status::conflict("chain link " + std::to_string(index) + " of sweep " + sweep_id +
                            " is " + *st + ", not waiting");
  return {};
}

}  // namespace

Status load_chain(sqlite3* db, Sweep& w) {
  w.chain.reset();
  w.links.clear();
  sql::Stmt c(db, "SELECT axis, chain_order FROM sweep_chains WHERE sweep_id = ?1");
  c.bind(1, w.id);
  Result<bool> row = c.step();
  if (!row.ok()) return row.status();
  if (!*row) return {};
  w.chain = SweepChain{c.text(0), c.text(1)};
  const std::string q = std::string("SELECT ") + kLinkColumns +
                        " FROM sweep_links WHERE sweep_id = ?1 ORDER BY idx";
  sql::Stmt s(db, q.c_str());
  s.bind(1, w.id);
  for (;;) {
    Result<bool> r = s.step();
    if (!r.ok()) return r.status();
    if (!*r) return {};
    w.links.push_back(row_to_link(s));
  }
}

Status insert_chain(sqlite3* db, const std::string& sweep_id, const SweepChain& chain,
                    const std::vector<ChainLink>& links) {
  sql::Stmt c(db, "INSERT INTO sweep_chains (sweep_id, axis, chain_order) VALUES (?1, ?2, ?3)");
  if (Status s = c.bind(1, sweep_id).bind(2, chain.axis).bind(3, chain.order).run(); !s.ok())
    return s;
  for (const ChainLink& l : links) {
    sql::Stmt ins(db,
                  "INSERT INTO sweep_links (sweep_id, idx, after_idx, step, axis_values, replica, "
                  "job_spec, target_strain, job_name, priority, state, reason) "
                  "VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9, ?10, ?11, ?12)");
    ins.bind(1, sweep_id).bind(2, l.index);
    ins.bind(3, l.after ? std::optional<double>(*l.after) : std::optional<double>());
    ins.bind(4, l.step).bind(5, l.values).bind(6, l.replica).bind(7, l.job_spec);
    ins.bind(8, l.target_strain).bind(9, l.job_name).bind(10, l.priority).bind(11, l.state);
    ins.bind(12, l.reason);
    if (Status s = ins.run(); !s.ok()) return s;
  }
  return {};
}

Result<std::vector<JobStore::WaitingLink>> JobStore::ready_links() {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  std::string cols;
  for (const char* c : {"idx", "after_idx", "step", "axis_values", "replica", "job_spec",
                        "target_strain", "job_name", "priority", "state", "reason"})
    cols += std::string(cols.empty() ? "" : ", ") + "l." + c;
  const std::string q =
      "SELECT l.sweep_id, " + cols +
      ", p.job_id, pl.reason FROM sweep_links l "
      "JOIN sweeps w ON w.id = l.sweep_id "
      "JOIN sweep_links pl ON pl.sweep_id = l.sweep_id AND pl.idx = l.after_idx "
      "LEFT JOIN sweep_points p ON p.sweep_id = l.sweep_id AND p.idx = l.after_idx "
      "WHERE l.state = 'waiting' AND pl.state != 'waiting' ORDER BY w.seq, l.idx";
  sql::Stmt s(db, q.c_str());
  std::vector<WaitingLink> out;
  for (;;) {
    Result<bool> r = s.step();
    if (!r.ok()) return r.status();
    if (!*r) return out;
    WaitingLink w;
    w.sweep_id = s.text(0);
    w.link = row_to_link(s, 1);
    w.parent_job = s.opt_text(12);
    w.parent_reason = s.opt_text(13);
    out.push_back(std::move(w));
  }
}

Result<std::string> JobStore::submit_link(const std::string& sweep_id, int index,
                                          const std::string& job_spec, double target_strain) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  if (Status s = require_waiting(db, sweep_id, index); !s.ok()) return s;
  const std::string q = std::string("SELECT ") + kLinkColumns +
                        " FROM sweep_links WHERE sweep_id = ?1 AND idx = ?2";
  sql::Stmt lq(db, q.c_str());
  lq.bind(1, sweep_id).bind(2, index);
  Result<bool> row = lq.step();
  if (!row.ok()) return row.status();
  const ChainLink link = row_to_link(lq);
  auto canonical = canonical_spec(job_spec);
  if (!canonical.ok()) return canonical.status();
  const std::string now = format_utc(env_->now());
  NewJob nj;
  nj.name = link.job_name;
  nj.priority = link.priority;
  nj.spec = job_spec;
  nj.target_strain = target_strain;
  auto made = insert_job(db, *env_, data_dir_, nj, *canonical, now);
  if (!made.ok()) return made.status();
  sql::Stmt ins(db,
                "INSERT INTO sweep_points (sweep_id, idx, axis_values, replica, job_id, reused) "
                "VALUES (?1, ?2, ?3, ?4, ?5, 0)");
  ins.bind(1, sweep_id).bind(2, index).bind(3, link.values).bind(4, link.replica).bind(5, *made);
  if (Status s = ins.run(); !s.ok()) return s;
  sql::Stmt up(db,
               "UPDATE sweep_links SET state = 'submitted' WHERE sweep_id = ?1 AND idx = ?2");
  if (Status s = up.bind(1, sweep_id).bind(2, index).run(); !s.ok()) return s;
  sql::Stmt touch(db, "UPDATE sweeps SET updated_at = ?1 WHERE id = ?2");
  if (Status s = touch.bind(1, now).bind(2, sweep_id).run(); !s.ok()) return s;
  if (Status s = tx.commit(); !s.ok()) return s;
  return *made;
}

Status JobStore::stop_link(const std::string& sweep_id, int index, const std::string& reason) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  if (Status s = require_waiting(db, sweep_id, index); !s.ok()) return s;
  sql::Stmt up(db,
               "UPDATE sweep_links SET state = 'stopped', reason = ?3 "
               "WHERE sweep_id = ?1 AND idx = ?2");
  if (Status s = up.bind(1, sweep_id).bind(2, index).bind(3, reason).run(); !s.ok()) return s;
  return tx.commit();
}

Status JobStore::reopen_links(const std::string& sweep_id) {
  auto lease = pool_->acquire();
  if (!lease.ok()) return lease.status();
  sqlite3* db = lease->get();
  sql::Tx tx(db);
  if (!tx.status().ok()) return tx.status();
  sql::Stmt up(db,
               "UPDATE sweep_links SET state = 'waiting', reason = NULL "
               "WHERE sweep_id = ?1 AND state = 'stopped'");
  if (Status s = up.bind(1, sweep_id).run(); !s.ok()) return s;
  return tx.commit();
}

}  // namespace lfdem::store
