// What a contact sub-model is, for the table in dem/contact/table.h.
//
// The contact law is a fixed sequence of five kinds of sub-model (model.h): normal force,
// normal and tangential damping, tangential force, rolling resistance, cohesion. A sub-model is
// one struct (a row) in the header of its law, with
//   - `kInfo`: its name (what job files and the parameter paths call it), its kind, its
//     parameters (name, job-file key, unit, bounds, default) and the `demcal verify` filter of
//     its checks;
//   - `active(p)`: whether the parameters switch it on at all (rolling friction 0 or cohesion
//     energy density 0: the kernel is skipped, not multiplied by zero), and `kAlwaysOn` when it
//     is never off (the law then makes no test for it);
//   - `build(p, a, b, k)`: its per-pair constants k[] from the parameters p and the two
//     materials, once per species pair at world creation;
//   - the kernel (one static function whose signature the kind fixes; see model.h) and, for
//     the kinds that store energy (normal, cohesion), `energy`.
// Parameters are named per kind: the rolling kind's parameters are the union of its rows'
// (mu_r, eta_r), so a value set for one rolling model survives a switch to another, as in a job
// file where `epsd_damping` may stand beside a cdt model. Everything is a plain struct or a
// static function: the world's inner loop calls the kernels directly, with no virtual calls.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>

/// A kernel of the contact law: inlined into the world's contact loops whatever the compiler's
/// size heuristics say (the dispatch over the table would otherwise leave them out of line).
#define DEMCAL_KERNEL [[gnu::always_inline]] inline

namespace demcal::dem {

struct MaterialDef;

enum class Kind : int { kNormal = 0, kDamping, kTangential, kRolling, kCohesion };
inline constexpr int kKinds = 5;
/// Parameters of one kind (the union over its rows) and constants of one row, at most.
inline constexpr int kMaxParams = 4;

/// "normal", "damping", "tangential", "rolling", "cohesion": the kind's name in parameter paths.
const char* kind_name(Kind k);

struct ParamSpec {
  const char* name = "";     ///< in parameter paths: interactions.<a>-<b>.<kind>.<name>
  const char* job_key = "";  ///< key of a simulate job's interaction entry (docs/job_format.md)
  const char* unit = "";
  double lo = 0, hi = 0;     ///< accepted range (unit: the parameter's)
  double fallback = 0;       ///< value when a job does not give it (unit: the parameter's)
  const char* meaning = "";
  bool required = false;     ///< every interaction entry of a job must give it
  bool on_off = false;       ///< a switch: only 0 (off) and 1 (on) are accepted
};

/// Whether `value` is accepted for `p`: within [lo, hi], and 0 or 1 for a switch.
bool param_accepts(const ParamSpec& p, double value);
/// The rule a refused value breaks: "must lie in [lo, hi]" or "must be 0 or 1".
std::string param_rule(const ParamSpec& p);

struct SubModelInfo {
  const char* name = "";
  Kind kind = Kind::kNormal;
  int n_params = 0;
  std::array<ParamSpec, kMaxParams> params{};
  const char* law = "";     ///< one line: the equation, for listings and reports
  const char* verify = "";  ///< `demcal verify --filter` text of its checks
  /// A rolling row with a spring: holds a body still below its critical slope (otherwise a
  /// constant torque can only bound the creep; docs/contact_models.md).
  bool holds_still = false;
  /// Its kernel reads ContactGeometry::I_roll (the world computes it only for such rows).
  bool uses_rolling_inertia = false;
  /// Its kernel keeps a spring torque in ContactHistory::m_roll (the world stores one only for
  /// such rows: HistoryStore).
  bool keeps_spring_torque = false;
};

/// Parameter values of one kind, by the kind's parameter slots (table.h: kind_params).
struct KindValues {
  int model = 0;                          ///< row index within the kind
  std::array<double, kMaxParams> value{}; ///< by the kind's parameter slot
};

/// What the rows' build() sees: the kind's values, looked up by parameter name.
class ParamValues {
 public:
  ParamValues(Kind kind, const KindValues& v) : kind_(kind), v_(v) {}
  double operator()(const char* name) const;  ///< throws std::logic_error for a name the kind lacks
 private:
  Kind kind_;
  const KindValues& v_;
};

/// Per-pair constants of one kind: the row that runs (−1: none, the kernel is skipped) and its
/// constants, in the row's own order (each row header documents its slots).
struct KindConstants {
  int model = -1;
  std::array<double, kMaxParams> k{};
};

/// Effective contact constants of one interaction, derived once at world creation
/// (make_contact_constants in table.h).
struct ContactConstants {
  std::array<KindConstants, kKinds> kind{};
  const KindConstants& operator[](Kind k) const { return kind[static_cast<int>(k)]; }
  KindConstants& operator[](Kind k) { return kind[static_cast<int>(k)]; }
};

/// The interaction parameters of one pair of species, or of one species against one wall
/// material: for every kind, the chosen row and the kind's parameter values. Defaults: every
/// kind's first row, every parameter's fallback.
struct InteractionDef {
  InteractionDef();
  std::array<KindValues, kKinds> kind;

  const KindValues& operator[](Kind k) const { return kind[static_cast<int>(k)]; }
  KindValues& operator[](Kind k) { return kind[static_cast<int>(k)]; }

  /// "<kind>.<parameter>" (e.g. "rolling.mu_r"), as in the parameter paths; throws
  /// std::invalid_argument naming what is known when the name is not.
  InteractionDef& set(const std::string& kind_dot_param, double value);
  double get(const std::string& kind_dot_param) const;
  /// The row named `model` of `kind` ("rolling", "epsd"); the parameter values stay.
  InteractionDef& set_model(Kind kind, const std::string& model);
  const char* model_name(Kind kind) const;
};

// --- compile-time lists of rows, and dispatch over them -------------------------------------

template <class... Rows>
struct ModelList {
  static constexpr int size = sizeof...(Rows);
};

namespace detail {
template <class F, class... Rows, std::size_t... I>
[[gnu::always_inline]] inline void visit_row(int id, F&& f, std::index_sequence<I...>) {
  (void)((static_cast<int>(I) == id ? (f(Rows{}), true) : false) || ...);
}
template <class F, class... Rows>
inline void visit_each(F&& f) {
  (f(Rows{}), ...);
}
template <class List>
struct ListOps;
template <class... Rows>
struct ListOps<ModelList<Rows...>> {
  template <class F>
  [[gnu::always_inline]] static void visit(int id, F&& f) {
    if constexpr (sizeof...(Rows) == 1 && (Rows::kAlwaysOn && ...)) {
      (void)id;
      (f(Rows{}), ...);  // one row that is never off: no test at all
    } else if constexpr (sizeof...(Rows) == 1) {
      if (id == 0) (f(Rows{}), ...);  // one row: one test (−1 is "off")
    } else {
      visit_row<F, Rows...>(id, std::forward<F>(f), std::index_sequence_for<Rows...>{});
    }
  }
  template <class F>
  static void each(F&& f) {
    visit_each<F, Rows...>(std::forward<F>(f));
  }
};
}  // namespace detail

/// Calls f(Row{}) for the row with index `id` of `List` (nothing for an index outside it).
template <class List, class F>
[[gnu::always_inline]] inline void visit_model(int id, F&& f) {
  detail::ListOps<List>::visit(id, std::forward<F>(f));
}
/// Calls f(Row{}) for every row of `List`, in order.
template <class List, class F>
inline void for_each_model(F&& f) {
  detail::ListOps<List>::each(std::forward<F>(f));
}

}  // namespace demcal::dem
