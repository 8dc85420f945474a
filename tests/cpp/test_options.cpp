#define BOOST_TEST_MODULE options
#include <boost/test/unit_test.hpp>

#include <cstddef>
#include <set>
#include <string>
#include <utility>

#include "hzd/gait_options.hpp"
#include "hzd/robot_model.hpp"

namespace {

/// Converts to any field type: T{Any, Any, ...} compiles for up to as many initialisers
/// as the aggregate T has fields.
struct Any {
  template <class T>
  operator T() const;
};

template <class T, class... A>
constexpr auto initialisable(int) -> decltype(T{std::declval<A>()...}, true) { return true; }
template <class T, class... A>
constexpr bool initialisable(...) { return false; }

/// Number of fields of the aggregate T (no bases).
template <class T, class... A>
constexpr std::size_t fieldCount() {
  if constexpr (initialisable<T, A..., Any>(0)) return fieldCount<T, A..., Any>();
  else return sizeof...(A);
}

}  // namespace

BOOST_AUTO_TEST_CASE(every_field_appears_exactly_once) {
  const auto& list = hzd::optionDescriptors();
  constexpr std::size_t nf = fieldCount<hzd::FormulationOptions>();
  constexpr std::size_t ns = fieldCount<hzd::SolverOptions>();
  BOOST_TEST(list.size() == nf + ns);
  const hzd::GaitOptions o;
  const char* base = reinterpret_cast<const char*>(&o);
  const char* solver = reinterpret_cast<const char*>(static_cast<const hzd::SolverOptions*>(&o));
  std::set<std::string> names;
  std::set<const void*> fields;
  std::size_t in_formulation = 0;
  for (const auto& d : list) {
    BOOST_TEST(names.insert(d.name).second, "duplicate name " << d.name);
    const void* a = d.address(o);
    BOOST_TEST(fields.insert(a).second, "two descriptors of one field: " << d.name);
    const char* p = static_cast<const char*>(a);
    BOOST_TEST_REQUIRE((p >= base && p < base + sizeof(hzd::GaitOptions)));
    const bool formulation = static_cast<const void*>(p) < static_cast<const void*>(solver);
    in_formulation += formulation;
    // The stored options are the formulation struct's (and the accuracy it was solved to).
    BOOST_TEST(d.stored == (formulation || d.name == "tol" || d.name == "max_iter"), d.name);
  }
  BOOST_TEST(in_formulation == nf);
}

BOOST_AUTO_TEST_CASE(descriptors_read_and_write_their_field) {
  hzd::GaitOptions o;
  for (const auto& d : hzd::optionDescriptors()) {
    BOOST_TEST(d.get(o) == d.default_text, d.name);
    BOOST_TEST(!d.help.empty(), d.name);
    BOOST_TEST((d.type == "int" || d.type == "float" || d.type == "bool" || d.type == "str"));
    for (const auto& c : d.choices) {  // every choice is accepted
      d.set(o, c);
      BOOST_TEST(d.get(o) == c);
    }
  }
  const auto& list = hzd::optionDescriptors();
  auto find = [&](const std::string& n) -> const hzd::OptionDescriptor& {
    for (const auto& d : list)
      if (d.name == n) return d;
    throw std::runtime_error("no option " + n);
  };
  find("nodes").set(o, "24");
  BOOST_TEST(o.nodes == 24);
  find("mu").set(o, "0.7");
  BOOST_TEST(o.mu == 0.7);
  find("normalize_by_distance").set(o, "true");
  BOOST_TEST(o.normalize_by_distance);
  find("phase").set(o, "state");
  BOOST_TEST((o.phase == hzd::PhaseType::State));
  BOOST_CHECK_THROW(find("nodes").set(o, "2.5"), hzd::ModelError);
  BOOST_CHECK_THROW(find("phase").set(o, "sideways"), hzd::ModelError);
  BOOST_TEST(find("mu").group == "formulation");
  BOOST_TEST(find("sole_half_width").group == "contact");
  BOOST_TEST(!find("sole_half_width").flag);
  BOOST_TEST(find("warm_mu_init").group == "warm_start");
  BOOST_TEST(!find("warm_mu_init").stored);
}

BOOST_AUTO_TEST_CASE(ipopt_overrides_parse_numbers_and_text) {
  const casadi::Dict o = hzd::parseIpoptOverrides("max_iter=5,tol=1e-3,mu_strategy=monotone,bad,x=");
  BOOST_TEST(o.at("ipopt.max_iter").is_int());
  BOOST_TEST(o.at("ipopt.max_iter").to_int() == 5);
  BOOST_TEST(o.at("ipopt.tol").is_double());
  BOOST_TEST(o.at("ipopt.tol").to_double() == 1e-3);
  BOOST_TEST(o.at("ipopt.mu_strategy").to_string() == "monotone");
  BOOST_TEST(o.count("ipopt.bad") == 0u);
  BOOST_TEST(o.at("ipopt.x").to_string() == "");
}
