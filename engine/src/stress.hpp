// The particle stress of spec §8 split by source: GU stresslets of lubricated pairs for a
// velocity field, the dashpot, spring and repulsion dipoles, and the M:E stresslets. An observer
// of the state and of the latest assembly's resisting slots: it reads them and writes nothing.
// The force balance uses it for stress control's rate, the sample fill for the output row.
//
// A view: it holds references to the state and the assembly, which must outlive it and stay
// unchanged while it is used; cheap to build, not thread-safe beyond what its referents allow.
// Results are in internal units (6 pi eta0 = 1, forces F_R*, lengths a_s), summed over pairs
// and not yet divided by the volume.
#pragma once

#include <Eigen/Dense>
#include <vector>

#include "assembly.hpp"
#include "lfdem/config.hpp"
#include "sim_state.hpp"

namespace lfdem::detail {

class StressBySource {
 public:
  // part: every sum over the pairs and slots of that part of the assembly (Assembly::parts(),
  // 0 or 1) only; -1, the default, over all of them.
  StressBySource(const ModelParams& model, const Particles& particles,
                 const std::vector<Pair>& pairs, const Assembly& assembly, int part = -1);

  // Each sum gives the whole tensor (T = WholeTensor, the output samples) or its shear
  // component alone (T = ShearComponent, stress control's rate); pair_laws.hpp.
  // -G.U' - H.Omega' of the lubricated (non-contact) resisting pairs for velocities U (6N).
  template <class T = WholeTensor>
  typename T::Type gu(const Eigen::VectorXd& U) const;
  // Dashpot dipoles of the contacts for velocities U; rate multiplies the affine (U-inf) term.
  template <class T = WholeTensor>
  typename T::Type dashpot(const Eigen::VectorXd& U, double rate) const;
  // Normal and tangential spring dipoles of the contacts.
  template <class T = WholeTensor>
  typename T::Type springs() const;
  // Repulsion dipoles of every listed pair (zero when repulsion is off).
  template <class T = WholeTensor>
  typename T::Type repulsion() const;
  // M:E stresslets of the lubricated resisting pairs at unit rate.
  template <class T = WholeTensor>
  typename T::Type me() const;
  // Stress control's two sums in one pass over the slots and one over the pairs:
  // s0 = gu(U0) + dashpot(U0, 0) + springs() + repulsion() and s1 = gu(U1) + dashpot(U1, 1) +
  // me(), each term summed apart in the same order as those calls sum it, so the results are
  // the same to the last bit; each slot's coefficients and blocks are read or made once.
  template <class T = WholeTensor>
  void control_sums(const Eigen::VectorXd& U0, const Eigen::VectorXd& U1, typename T::Type& s0,
                    typename T::Type& s1) const;

 private:
  template <class T>
  typename T::Type gu_term(std::size_t slot, const Pair& p, const Eigen::VectorXd& U) const;
  template <class T>
  typename T::Type dashpot_term(const PairBlocks& b, const Pair& p, const Eigen::VectorXd& U, double rate) const;
  template <class T>
  typename T::Type spring_term(const Pair& p) const;
  template <class T>
  typename T::Type repulsion_term(const Pair& p) const;
  bool repulsion_on() const;

  const ModelParams& model_;
  const Particles& particles_;
  const std::vector<Pair>& pairs_;
  const Assembly& assembly_;
  std::size_t slot_begin_ = 0, slot_end_ = 0, pair_begin_ = 0, pair_end_ = 0;
};

}  // namespace lfdem::detail
