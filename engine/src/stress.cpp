// The stress of spec §8 by source, read from the state and the latest assembly.
#include "stress.hpp"

namespace lfdem::detail {

StressBySource::StressBySource(const ModelParams& model, const Particles& particles,
                               const std::vector<Pair>& pairs, const Assembly& assembly, int part)
    : model_(model), particles_(particles), pairs_(pairs), assembly_(assembly) {
  if (part < 0) {
    slot_end_ = assembly.resisting_pairs().size();
    pair_end_ = pairs.size();
  } else {
    const Assembly::Parts& p = assembly.parts();
    slot_begin_ = p.slot_begin[part];
    slot_end_ = p.slot_begin[part + 1];
    pair_begin_ = p.pair_begin[part];
    pair_end_ = p.pair_begin[part + 1];
  }
}

// One pair's or slot's term of each sum; the sums below add them in slot or pair order.
template <class T>
typename T::Type StressBySource::gu_term(size_t s, const Pair& p, const Eigen::VectorXd& U) const {
  typename T::Type si, sj;
  gu_stresslets<T>(assembly_.coefficients()[s], p.n, U.segment<6>(6 * p.i), U.segment<6>(6 * p.j),
                   model_.rotlet_stress == RotletStressCoefficient::YH, si, sj);
  return si + sj;
}

template <class T>
typename T::Type StressBySource::dashpot_term(const PairBlocks& b, const Pair& p, const Eigen::VectorXd& U,
                                              double rate) const {
  Vec3 f = -(b.ii.topRows<3>() * U.segment<6>(6 * p.i) + b.ij.topRows<3>() * U.segment<6>(6 * p.j));
  if (rate != 0) f += rate * dashpot_uinf_force(b, p, particles_.x[p.i], particles_.x[p.j], particles_.box.Lz);
  return T::outer(p.rvec, f);
}

template <class T>
typename T::Type StressBySource::spring_term(const Pair& p) const {
  const double abar = 0.5 * (particles_.a[p.i] + particles_.a[p.j]);
  const Vec3 f = normal_spring_on_i(model_.kn, abar, p.xi, p.n) + model_.kt * abar * p.stretch;
  return T::outer(p.rvec, f);
}

template <class T>
typename T::Type StressBySource::repulsion_term(const Pair& p) const {
  const double ai = particles_.a[p.i], aj = particles_.a[p.j];
  const Vec3 f = repulsion_on_i(model_.repulsion_amplitude, model_.debye_length, ai, aj, p.r - ai - aj, p.n);
  return T::outer(p.rvec, f);
}

bool StressBySource::repulsion_on() const { return model_.debye_length > 0 && model_.repulsion_amplitude > 0; }

template <class T>
typename T::Type StressBySource::gu(const Eigen::VectorXd& U) const {
  typename T::Type S = T::zero();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  for (size_t s = slot_begin_; s < slot_end_; ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact != kNoContact) continue;  // no stresslet at contact
    S += gu_term<T>(s, p, U);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::me() const {
  typename T::Type S = T::zero();
  const Mat3 Ehat = unit_shear_rate_tensor();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  const std::vector<PairResistance>& coeff = assembly_.coefficients();
  for (size_t s = slot_begin_; s < slot_end_; ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact != kNoContact) continue;
    S += me_stresslet<T>(coeff[s], p.n, Ehat);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::dashpot(const Eigen::VectorXd& U, double rate) const {
  typename T::Type S = T::zero();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  for (size_t s = slot_begin_; s < slot_end_; ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact == kNoContact) continue;
    S += dashpot_term<T>(assembly_.blocks(s, p), p, U, rate);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::springs() const {
  typename T::Type S = T::zero();
  for (size_t k = pair_begin_; k < pair_end_; ++k) {
    const Pair& p = pairs_[k];
    if (p.contact == kNoContact) continue;
    S += spring_term<T>(p);
  }
  return S;
}

template <class T>
typename T::Type StressBySource::repulsion() const {
  typename T::Type S = T::zero();
  if (!repulsion_on()) return S;
  for (size_t k = pair_begin_; k < pair_end_; ++k) S += repulsion_term<T>(pairs_[k]);
  return S;
}

template <class T>
void StressBySource::control_sums(const Eigen::VectorXd& U0, const Eigen::VectorXd& U1, typename T::Type& s0,
                                  typename T::Type& s1) const {
  typename T::Type gu0 = T::zero(), gu1 = T::zero(), me = T::zero(), dash0 = T::zero(), dash1 = T::zero();
  const Mat3 Ehat = unit_shear_rate_tensor();
  const std::vector<int>& res_pair = assembly_.resisting_pairs();
  const std::vector<PairResistance>& coeff = assembly_.coefficients();
  for (size_t s = slot_begin_; s < slot_end_; ++s) {
    const Pair& p = pairs_[res_pair[s]];
    if (p.contact == kNoContact) {
      gu0 += gu_term<T>(s, p, U0);
      gu1 += gu_term<T>(s, p, U1);
      me += me_stresslet<T>(coeff[s], p.n, Ehat);
    } else {
      const PairBlocks b = assembly_.blocks(s, p);  // made once for both sums
      dash0 += dashpot_term<T>(b, p, U0, 0);
      dash1 += dashpot_term<T>(b, p, U1, 1);
    }
  }
  typename T::Type springs = T::zero(), repulsion = T::zero();
  const bool repulse = repulsion_on();
  for (size_t k = pair_begin_; k < pair_end_; ++k) {
    const Pair& p = pairs_[k];
    if (p.contact != kNoContact) springs += spring_term<T>(p);
    if (repulse) repulsion += repulsion_term<T>(p);
  }
  s0 = gu0 + dash0 + springs + repulsion;
  s1 = gu1 + dash1 + me;
}

#define LFDEM_STRESS_SUMS(T)                                                    \
  template T::Type StressBySource::gu<T>(const Eigen::VectorXd&) const;          \
  template T::Type StressBySource::dashpot<T>(const Eigen::VectorXd&, double) const; \
  template T::Type StressBySource::springs<T>() const;                          \
  template T::Type StressBySource::repulsion<T>() const;                        \
  template T::Type StressBySource::me<T>() const;                               \
  template void StressBySource::control_sums<T>(const Eigen::VectorXd&, const Eigen::VectorXd&, T::Type&, T::Type&) const;
LFDEM_STRESS_SUMS(WholeTensor)
LFDEM_STRESS_SUMS(ShearComponent)
#undef LFDEM_STRESS_SUMS

}  // namespace lfdem::detail
