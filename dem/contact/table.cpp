#include "dem/contact/table.h"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "dem/material.h"

namespace demcal::dem {

namespace {

struct KindTable {
  std::vector<const SubModelInfo*> rows;
  std::vector<ParamSpec> params;
};

template <class List>
KindTable make_kind_table() {
  KindTable t;
  for_each_model<List>([&](auto row) {
    const SubModelInfo& info = decltype(row)::kInfo;
    t.rows.push_back(&info);
    for (int p = 0; p < info.n_params; ++p) {
      bool known = false;
      for (const ParamSpec& q : t.params) known = known || std::string(q.name) == info.params[p].name;
      if (!known) t.params.push_back(info.params[p]);
    }
  });
  if (static_cast<int>(t.params.size()) > kMaxParams) throw std::logic_error("a kind has too many parameters");
  return t;
}

const std::array<KindTable, kKinds>& tables() {
  static const std::array<KindTable, kKinds> t = [] {
    std::array<KindTable, kKinds> out;
    for_each_kind([&](Kind k, auto list) { out[static_cast<int>(k)] = make_kind_table<decltype(list)>(); });
    return out;
  }();
  return t;
}

constexpr const char* kKindNames[kKinds] = {"normal", "damping", "tangential", "rolling", "cohesion"};

}  // namespace

const char* kind_name(Kind k) { return kKindNames[static_cast<int>(k)]; }

const std::vector<const SubModelInfo*>& rows(Kind kind) { return tables()[static_cast<int>(kind)].rows; }

std::vector<const SubModelInfo*> all_rows() {
  std::vector<const SubModelInfo*> out;
  for (const KindTable& t : tables()) out.insert(out.end(), t.rows.begin(), t.rows.end());
  return out;
}

const std::vector<ParamSpec>& kind_params(Kind kind) { return tables()[static_cast<int>(kind)].params; }

int param_slot(Kind kind, const std::string& param) {
  const auto& ps = kind_params(kind);
  for (size_t i = 0; i < ps.size(); ++i) {
    if (param == ps[i].name) return static_cast<int>(i);
  }
  return -1;
}

int model_index(Kind kind, const std::string& model) {
  const auto& rs = rows(kind);
  for (size_t i = 0; i < rs.size(); ++i) {
    if (model == rs[i]->name) return static_cast<int>(i);
  }
  return -1;
}

bool kind_from_name(const std::string& name, Kind& kind) {
  for (int k = 0; k < kKinds; ++k) {
    if (name == kKindNames[k]) {
      kind = static_cast<Kind>(k);
      return true;
    }
  }
  return false;
}

bool row_uses(Kind kind, int model, const std::string& param) {
  const SubModelInfo& info = *rows(kind).at(model);
  for (int p = 0; p < info.n_params; ++p) {
    if (param == info.params[p].name) return true;
  }
  return false;
}

bool param_accepts(const ParamSpec& p, double value) {
  if (p.on_off) return value == 0.0 || value == 1.0;
  return value >= p.lo && value <= p.hi;
}

std::string param_rule(const ParamSpec& p) {
  if (p.on_off) return "must be 0 or 1";
  std::ostringstream rule;
  rule << "must lie in [" << p.lo << ", " << p.hi << "]";
  return rule.str();
}

double ParamValues::operator()(const char* name) const {
  const int slot = param_slot(kind_, name);
  if (slot < 0) throw std::logic_error(std::string("no parameter ") + name + " in kind " + kind_name(kind_));
  return v_.value[slot];
}

InteractionDef::InteractionDef() {
  for (int k = 0; k < kKinds; ++k) {
    const auto& ps = kind_params(static_cast<Kind>(k));
    kind[k].model = 0;
    for (size_t p = 0; p < ps.size(); ++p) kind[k].value[p] = ps[p].fallback;
  }
}

namespace {

void split_kind_param(const std::string& s, Kind& kind, int& slot) {
  const auto dot = s.find('.');
  const std::string k = s.substr(0, dot);
  if (dot == std::string::npos || !kind_from_name(k, kind)) {
    throw std::invalid_argument("'" + s + "' is not <kind>.<parameter> (kinds: normal, damping, tangential, rolling, cohesion)");
  }
  slot = param_slot(kind, s.substr(dot + 1));
  if (slot < 0) {
    std::string known;
    for (const ParamSpec& p : kind_params(kind)) known += (known.empty() ? "" : ", ") + std::string(p.name);
    throw std::invalid_argument("the " + k + " kind has no parameter '" + s.substr(dot + 1) + "' (it has: " +
                                (known.empty() ? "none" : known) + ")");
  }
}

}  // namespace

InteractionDef& InteractionDef::set(const std::string& kind_dot_param, double value) {
  Kind k;
  int slot;
  split_kind_param(kind_dot_param, k, slot);
  (*this)[k].value[slot] = value;
  return *this;
}

double InteractionDef::get(const std::string& kind_dot_param) const {
  Kind k;
  int slot;
  split_kind_param(kind_dot_param, k, slot);
  return (*this)[k].value[slot];
}

InteractionDef& InteractionDef::set_model(Kind k, const std::string& model) {
  const int m = model_index(k, model);
  if (m < 0) {
    std::string known;
    for (const SubModelInfo* r : rows(k)) known += (known.empty() ? "" : ", ") + std::string(r->name);
    throw std::invalid_argument(std::string("no ") + kind_name(k) + " model '" + model + "' (known: " + known + ")");
  }
  (*this)[k].model = m;
  return *this;
}

const char* InteractionDef::model_name(Kind k) const { return rows(k).at((*this)[k].model)->name; }

double damping_beta(double restitution) {
  if (restitution >= 1.0) return 0.0;
  const double ln_e = std::log(restitution);
  return -ln_e / std::sqrt(ln_e * ln_e + kPi * kPi);
}

double effective_youngs_modulus(const MaterialDef& a, const MaterialDef& b) {
  auto inv_E = [](const MaterialDef& m) { return m.rigid ? 0.0 : (1.0 - m.poisson * m.poisson) / m.youngs_modulus(); };
  return 1.0 / (inv_E(a) + inv_E(b));
}

double effective_shear_modulus(const MaterialDef& a, const MaterialDef& b) {
  auto inv_G = [](const MaterialDef& m) { return m.rigid ? 0.0 : (2.0 - m.poisson) / m.shear_modulus; };
  return 1.0 / (inv_G(a) + inv_G(b));
}

ContactConstants make_contact_constants(const MaterialDef& a, const MaterialDef& b, const InteractionDef& inter) {
  ContactConstants c;
  for_each_kind([&](Kind kind, auto list) {
    const KindValues& v = inter[kind];
    const ParamValues p(kind, v);
    KindConstants& kc = c[kind];
    kc.model = -1;
    visit_model<decltype(list)>(v.model, [&](auto row) {
      using Row = decltype(row);
      if (Row::active(p)) {
        kc.model = v.model;
        Row::build(p, a, b, kc);
      }
    });
  });
  return c;
}

}  // namespace demcal::dem
