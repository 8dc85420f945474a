#include "hzd/split_derivatives.hpp"

#include <algorithm>
#include <stdexcept>

namespace hzd {

using casadi::DM;
using casadi::Function;
using casadi::Sparsity;

namespace {

/// A Function called on raw buffers with its own work arrays and memory.
struct Caller {
  Function f;
  std::vector<const double*> arg;
  std::vector<double*> res;
  std::vector<casadi_int> iw;
  std::vector<double> w;
  int mem = -1;
  explicit Caller(const Function& fn)
      : f(fn), arg(fn.sz_arg(), nullptr), res(fn.sz_res(), nullptr), iw(fn.sz_iw()), w(fn.sz_w()) {
    mem = static_cast<int>(f.checkout());
  }
  ~Caller() { f.release(mem); }
  Caller(const Caller&) = delete;
  Caller& operator=(const Caller&) = delete;
  void operator()(std::initializer_list<const double*> in, std::initializer_list<double*> out) {
    std::copy(in.begin(), in.end(), arg.begin());
    std::copy(out.begin(), out.end(), res.begin());
    if (f(arg.data(), res.data(), iw.data(), w.data(), mem))
      throw std::runtime_error("evaluation of " + f.name() + " failed");
  }
};

/// dst[to[i]] += coef[i] * src[from[i]] for all i.
struct Scatter {
  std::vector<int> from, to;
  std::vector<double> coef;
  void apply(const double* src, double* dst) const {
    const std::size_t n = from.size();
    for (std::size_t i = 0; i < n; ++i) dst[to[i]] += coef[i] * src[from[i]];
  }
};

/// Columns of a constant sparse matrix: for each column, (row, value) pairs.
struct Columns {
  std::vector<casadi_int> colind, row;
  std::vector<double> val;
  explicit Columns(const DM& m) : colind(m.sparsity().get_colind()), row(m.sparsity().get_row()), val(m.nonzeros()) {}
};

}  // namespace

struct SplitDerivatives::Data {
  int nx = 0, np = 0, ng = 0, nZ = 0, nY = 0;
  std::vector<NodeBlock> blocks;
  std::vector<int> jac_off, hess_off;  ///< per block: offset of its kernel outputs in jbuf / hbuf
  Caller zfun, rest_jac, rest_hess;
  std::vector<std::unique_ptr<Caller>> kjac, khess;  ///< per block
  Sparsity jac_sp, hess_sp;
  Scatter jac_rest, jac_nodes, hess_rest, hess_nodes, g_nodes, weights;
  std::vector<double> Z, Y, W, gbuf, jbuf, hbuf, rest_nz;
  bool compiled = true;

  Data(const Function& z, const Function& rj, const Function& rh) : zfun(z), rest_jac(rj), rest_hess(rh) {}

  void evalZ(const double* x, const double* p) { zfun({x, p}, {Z.data()}); }
};

namespace {

std::vector<int> nzIndex(const Sparsity& sp, const std::vector<casadi_int>& r, const std::vector<casadi_int>& c) {
  std::vector<casadi_int> lin(r.size());
  for (std::size_t i = 0; i < r.size(); ++i) lin[i] = r[i] + c[i] * sp.size1();
  sp.get_nz(lin);
  std::vector<int> out(lin.begin(), lin.end());
  for (int v : out)
    if (v < 0) throw std::logic_error("SplitDerivatives: entry outside the assembled pattern");
  return out;
}

}  // namespace

class SplitDerivatives::Jac : public casadi::Callback {
 public:
  Jac(const std::string& name, std::shared_ptr<Data> d) : d_(std::move(d)) { construct(name, casadi::Dict()); }
  casadi_int get_n_in() override { return 2; }
  casadi_int get_n_out() override { return 2; }
  std::string get_name_in(casadi_int i) override { return i == 0 ? "x" : "p"; }
  std::string get_name_out(casadi_int i) override { return i == 0 ? "g" : "jac_g_x"; }
  Sparsity get_sparsity_in(casadi_int i) override { return Sparsity::dense(i == 0 ? d_->nx : d_->np); }
  Sparsity get_sparsity_out(casadi_int i) override { return i == 0 ? Sparsity::dense(d_->ng) : d_->jac_sp; }
  bool has_eval_buffer() const override { return true; }
  int eval_buffer(const double** arg, const std::vector<casadi_int>&, double** res,
                  const std::vector<casadi_int>&) const override {
    Data& d = *d_;
    const double *x = arg[0], *p = arg[1];
    d.evalZ(x, p);
    d.rest_jac({x, p}, {d.gbuf.data(), d.rest_nz.data()});
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
      const NodeBlock& nb = d.blocks[b];
      const int nnz = static_cast<int>(nb.kernels.jac.nnz_out(1));
      for (int k = 0; k < nb.K; ++k)
        (*d.kjac[b])({d.Z.data() + nb.z_off + k * nb.kernels.nz},
                     {d.Y.data() + nb.y_off + k * nb.kernels.ny, d.jbuf.data() + d.jac_off[b] + k * nnz});
    }
    if (double* g = res[0]) {
      std::copy(d.gbuf.begin(), d.gbuf.end(), g);
      d.g_nodes.apply(d.Y.data(), g);
    }
    if (double* J = res[1]) {
      std::fill(J, J + d.jac_sp.nnz(), 0.0);
      d.jac_rest.apply(d.rest_nz.data(), J);
      d.jac_nodes.apply(d.jbuf.data(), J);
    }
    return 0;
  }

 private:
  std::shared_ptr<Data> d_;
};

class SplitDerivatives::Hess : public casadi::Callback {
 public:
  Hess(const std::string& name, std::shared_ptr<Data> d) : d_(std::move(d)) { construct(name, casadi::Dict()); }
  casadi_int get_n_in() override { return 4; }
  casadi_int get_n_out() override { return 1; }
  std::string get_name_in(casadi_int i) override {
    static const char* n[] = {"x", "p", "lam_f", "lam_g"};
    return n[i];
  }
  std::string get_name_out(casadi_int) override { return "triu_hess_gamma_x_x"; }
  Sparsity get_sparsity_in(casadi_int i) override {
    const int n[] = {d_->nx, d_->np, 1, d_->ng};
    return Sparsity::dense(n[i]);
  }
  Sparsity get_sparsity_out(casadi_int) override { return d_->hess_sp; }
  bool has_eval_buffer() const override { return true; }
  int eval_buffer(const double** arg, const std::vector<casadi_int>&, double** res,
                  const std::vector<casadi_int>&) const override {
    Data& d = *d_;
    const double *x = arg[0], *p = arg[1], *lam_f = arg[2], *lam_g = arg[3];
    const double zero = 0.0;
    if (!lam_f) lam_f = &zero;
    d.evalZ(x, p);
    std::fill(d.W.begin(), d.W.end(), 0.0);
    if (lam_g) d.weights.apply(lam_g, d.W.data());
    d.rest_hess({x, p, lam_f, lam_g}, {d.rest_nz.data()});
    for (std::size_t b = 0; b < d.blocks.size(); ++b) {
      const NodeBlock& nb = d.blocks[b];
      const int nnz = static_cast<int>(nb.kernels.hess.nnz_out(0));
      for (int k = 0; k < nb.K; ++k)
        (*d.khess[b])({d.Z.data() + nb.z_off + k * nb.kernels.nz, d.W.data() + nb.y_off + k * nb.kernels.ny},
                      {d.hbuf.data() + d.hess_off[b] + k * nnz});
    }
    if (double* H = res[0]) {
      std::fill(H, H + d.hess_sp.nnz(), 0.0);
      d.hess_rest.apply(d.rest_nz.data(), H);
      d.hess_nodes.apply(d.hbuf.data(), H);
    }
    return 0;
  }

 private:
  std::shared_ptr<Data> d_;
};

SplitDerivatives::SplitDerivatives(const std::string& name, const Function& zfun, const DM& A,
                                   const DM& B, std::vector<NodeBlock> blocks,
                                   const Function& rest_jac, const Function& rest_hess,
                                   const Sparsity& jac_mask)
    : data_(std::make_shared<Data>(zfun, rest_jac, rest_hess)) {
  Data& d = *data_;
  d.nx = static_cast<int>(zfun.nnz_in(0));
  d.np = static_cast<int>(zfun.nnz_in(1));
  d.nZ = static_cast<int>(zfun.nnz_out(0));
  d.ng = static_cast<int>(A.size1());
  d.nY = static_cast<int>(A.size2());
  if (B.size1() != d.nZ || B.size2() != d.nx) throw std::logic_error("SplitDerivatives: B must be nZ x nx");
  d.blocks = std::move(blocks);
  const Columns Ac(A), Bt(DM(B.T()));  // columns of A (one per Y entry), of B' (one per Z entry)

  // Node outputs into g, and multipliers onto node outputs (w = A' lam).
  for (int gy = 0; gy < d.nY; ++gy)
    for (casadi_int e = Ac.colind[gy]; e < Ac.colind[gy + 1]; ++e) {
      d.g_nodes.from.push_back(gy), d.g_nodes.to.push_back(static_cast<int>(Ac.row[e])), d.g_nodes.coef.push_back(Ac.val[e]);
      d.weights.from.push_back(static_cast<int>(Ac.row[e])), d.weights.to.push_back(gy), d.weights.coef.push_back(Ac.val[e]);
    }

  // Kernel nonzeros -> (row, col, coefficient) of the assembled matrices.
  std::vector<casadi_int> jr, jc, hr, hc;
  int joff = 0, hoff = 0;
  for (const NodeBlock& nb : d.blocks) {
    d.compiled = d.compiled && nb.kernels.compiled;
    d.jac_off.push_back(joff);
    d.hess_off.push_back(hoff);
    d.kjac.push_back(std::make_unique<Caller>(nb.kernels.jac));
    d.khess.push_back(std::make_unique<Caller>(nb.kernels.hess));
    const Sparsity& Js = nb.kernels.jac.sparsity_out(1);
    const Sparsity& Hs = nb.kernels.hess.sparsity_out(0);
    const std::vector<casadi_int> jci = Js.get_colind(), jri = Js.get_row();
    const std::vector<casadi_int> hci = Hs.get_colind(), hri = Hs.get_row();
    for (int k = 0; k < nb.K; ++k) {
      const int yb = nb.y_off + k * nb.kernels.ny, zb = nb.z_off + k * nb.kernels.nz;
      for (int c = 0; c < nb.kernels.nz; ++c)
        for (casadi_int e = jci[c]; e < jci[c + 1]; ++e) {
          const int gy = yb + static_cast<int>(jri[e]), gz = zb + c;
          for (casadi_int ea = Ac.colind[gy]; ea < Ac.colind[gy + 1]; ++ea)
            for (casadi_int eb = Bt.colind[gz]; eb < Bt.colind[gz + 1]; ++eb) {
              if (Ac.val[ea] * Bt.val[eb] == 0.0) continue;  // structural zeros of A or B
              jr.push_back(Ac.row[ea]), jc.push_back(Bt.row[eb]);
              d.jac_nodes.from.push_back(joff + k * static_cast<int>(Js.nnz()) + static_cast<int>(e));
              d.jac_nodes.coef.push_back(Ac.val[ea] * Bt.val[eb]);
            }
        }
      for (int c = 0; c < nb.kernels.nz; ++c)
        for (casadi_int e = hci[c]; e < hci[c + 1]; ++e) {
          const int r = static_cast<int>(hri[e]);
          const int gr = zb + r, gc = zb + c;
          const int src = hoff + k * static_cast<int>(Hs.nnz()) + static_cast<int>(e);
          // H(r, c) = H(c, r) enters (B'HB)(i, j) with B(r, i) B(c, j) and, for r != c, also
          // with B(c, i) B(r, j); only the upper triangle (i <= j) is kept.
          for (casadi_int ei = Bt.colind[gr]; ei < Bt.colind[gr + 1]; ++ei)
            for (casadi_int ej = Bt.colind[gc]; ej < Bt.colind[gc + 1]; ++ej) {
              const casadi_int i = Bt.row[ei], j = Bt.row[ej];
              const double cf = Bt.val[ei] * Bt.val[ej];
              if (cf == 0.0) continue;
              auto add = [&](casadi_int a, casadi_int b) {
                if (a > b) return;
                hr.push_back(a), hc.push_back(b);
                d.hess_nodes.from.push_back(src);
                d.hess_nodes.coef.push_back(cf);
              };
              add(i, j);
              if (r != c) add(j, i);
            }
        }
    }
    joff += nb.K * static_cast<int>(Js.nnz());
    hoff += nb.K * static_cast<int>(Hs.nnz());
  }
  const Sparsity rj = rest_jac.sparsity_out(1), rh = rest_hess.sparsity_out(0);
  d.jac_sp = rj + Sparsity::triplet(d.ng, d.nx, jr, jc);
  if (!jac_mask.is_null() && !jac_mask.is_empty()) {
    // Keep the kernel contributions inside the mask (the rest's are filtered by restMap).
    d.jac_sp = d.jac_sp * jac_mask;  // intersection
    std::vector<casadi_int> lin(jr.size());
    for (std::size_t i = 0; i < jr.size(); ++i) lin[i] = jr[i] + jc[i] * d.ng;
    d.jac_sp.get_nz(lin);
    Scatter& s = d.jac_nodes;
    std::size_t n = 0;
    for (std::size_t i = 0; i < jr.size(); ++i)
      if (lin[i] >= 0) {
        jr[n] = jr[i], jc[n] = jc[i], s.from[n] = s.from[i], s.coef[n] = s.coef[i];
        ++n;
      }
    jr.resize(n), jc.resize(n), s.from.resize(n), s.coef.resize(n);
  }
  d.hess_sp = rh + Sparsity::triplet(d.nx, d.nx, hr, hc);
  if (!d.hess_sp.is_triu()) throw std::logic_error("SplitDerivatives: Hessian pattern not upper triangular");
  d.jac_nodes.to = nzIndex(d.jac_sp, jr, jc);
  d.hess_nodes.to = nzIndex(d.hess_sp, hr, hc);
  auto restMap = [](const Sparsity& rest, const Sparsity& all, Scatter& s) {
    std::vector<casadi_int> r, c, lin;
    rest.get_triplet(r, c);
    for (std::size_t i = 0; i < r.size(); ++i) lin.push_back(r[i] + c[i] * all.size1());
    all.get_nz(lin);
    for (std::size_t i = 0; i < r.size(); ++i)
      if (lin[i] >= 0) {  // (entries outside a mask are structural zeros)
        s.from.push_back(static_cast<int>(i));
        s.to.push_back(static_cast<int>(lin[i]));
        s.coef.push_back(1.0);
      }
  };
  restMap(rj, d.jac_sp, d.jac_rest);
  restMap(rh, d.hess_sp, d.hess_rest);

  d.Z.resize(d.nZ);
  d.Y.resize(d.nY);
  d.W.resize(d.nY);
  d.gbuf.resize(d.ng);
  d.jbuf.resize(joff);
  d.hbuf.resize(hoff);
  d.rest_nz.resize(std::max(rj.nnz(), rh.nnz()));
  jac_ = std::make_unique<Jac>(name + "_jac_g", data_);
  hess_ = std::make_unique<Hess>(name + "_hess_l", data_);
}

SplitDerivatives::~SplitDerivatives() = default;

Function SplitDerivatives::jacobian() const { return *jac_; }
Function SplitDerivatives::hessian() const { return *hess_; }
bool SplitDerivatives::compiled() const { return data_->compiled; }

}  // namespace hzd
