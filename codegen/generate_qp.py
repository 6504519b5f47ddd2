#!/usr/bin/env python3
"""Generate a fixed-size, allocation-free OCP QP solver for one MPC stage from its JSON spec.

Usage: generate_qp.py --spec codegen/stage2.json --repo-root . --out-dir build/generated/mpc/generated

Writes <stem>_qp.hpp, <stem>_qp.cpp and one <stem>_qp_factor<M>.cpp per free-input count M
that the spec's input groups allow, where <stem> is the last component of the spec's namespace
(stage1, stage2, ...). The Riccati step for each M is its own translation unit, so the build
compiles them in parallel and no single file is large. `--list-outputs` prints the names of
the files a spec gives, one per line, without writing anything (the build reads it at
configure time). The output depends only on the spec: no timestamps, no absolute paths, so
regenerating and comparing byte for byte is a valid test.

What is generated: the dimensions and tolerances as constexpr constants, the D sparsity
pattern as named constexpr arrays, the Problem struct the caller fills (members shaped by the
declared structure: a diagonal weight is a vector, a zero block is absent, a sparse D keeps
only its nonzeros), and the small structure-specialised kernels (straight-line code for D u,
D'y and D'WD on the pattern, diagonal weight updates, and the products with A_k and B_k on
their declared patterns, A_pattern and B_pattern, with the masks that check them). The interior-point algorithm itself is
a hand-written template: mpc/riccati_ipm.hpp (the default, "method": "riccati"), or, for a
stage with input bounds only and no cross terms, mpc/condensed_ipm.hpp ("method":
"condensed": the states eliminated, the iterations on the inputs alone; no factor files).
docs/solver.md describes them.

Standard library only.
"""

import argparse
import json
import os
import string
import sys

GENERATOR = "codegen/generate_qp.py"
SIDES = ("none", "lower", "upper", "both")
# The interior-point cores a spec can choose (solver.method), and their class templates.
METHODS = {
    "riccati": ("mpc/riccati_ipm.hpp", "RiccatiIpm"),
    "condensed": ("mpc/condensed_ipm.hpp", "CondensedIpm"),
}


class SpecError(Exception):
    pass


# ----------------------------------------------------------------------------------------
# Spec loading and checking
# ----------------------------------------------------------------------------------------

def load_spec(path):
    """Loads a spec, resolving "extends" (a path relative to the spec) by shallow override."""
    with open(path, "r", encoding="utf-8") as f:
        spec = json.load(f)
    base_name = spec.pop("extends", None)
    if base_name is None:
        return spec, [path]
    base_path = os.path.join(os.path.dirname(path), base_name)
    base, chain = load_spec(base_path)  # specs are a short chain, written by people
    merged = dict(base)
    merged.update(spec)
    return merged, chain + [path]


def require(cond, message):
    if not cond:
        raise SpecError(message)


def number(value):
    """A C++ double literal that round-trips exactly."""
    text = repr(float(value))
    if "e" not in text and "." not in text and "inf" not in text:
        text += ".0"
    return text


def check_spec(spec):
    for key in ("namespace", "horizon", "dt", "states", "inputs", "weights", "input_bounds",
                "rows", "terminal_rows", "solver", "workspace_budget_bytes"):
        require(key in spec, "spec misses '%s'" % key)
    ns = spec["namespace"]
    require(all(part.isidentifier() for part in ns.split("::")), "bad namespace " + ns)
    nx, nu = len(spec["states"]), len(spec["inputs"])
    require(spec["horizon"] >= 1 and nx >= 1 and nu >= 1, "empty dimensions")
    require(nu <= 127, "at most 127 inputs")
    w = spec["weights"]
    require(w.get("Q") in ("diagonal", "dense"), "weights.Q: diagonal or dense")
    require(w.get("R") in ("diagonal", "dense"), "weights.R: diagonal or dense")
    require(w.get("S") in ("zero", "dense"), "weights.S: zero or dense")
    require(len(spec["input_bounds"]) == nu, "input_bounds needs one entry per input")
    if "input_groups" in spec:
        groups = spec["input_groups"]
        require(isinstance(groups, list) and all(isinstance(g, list) and g for g in groups),
                "input_groups: a list of non-empty lists of input indices")
        flat = [i for g in groups for i in g]
        require(all(isinstance(i, int) for i in flat) and sorted(flat) == list(range(nu)),
                "input_groups must hold every input exactly once")
    require(all(b in SIDES for b in spec["input_bounds"]), "input_bounds entries: " + str(SIDES))
    rows = spec["rows"]
    nc = rows["count"]
    if nc > 0:
        require(rows.get("C") in ("zero", "dense"), "rows.C: zero or dense")
        require(rows.get("D") in ("zero", "dense", "pattern"), "rows.D: zero, dense or pattern")
        require(len(rows.get("bounds", [])) == nc, "rows.bounds needs one entry per row")
        require(all(b in SIDES for b in rows["bounds"]), "rows.bounds entries: " + str(SIDES))
        if rows["D"] == "pattern":
            pattern = rows.get("D_pattern")
            require(isinstance(pattern, list) and len(pattern) == nc, "D_pattern: one list per row")
            for cols in pattern:
                require(all(0 <= c < nu for c in cols), "D_pattern column out of range")
                require(len(set(cols)) == len(cols), "D_pattern repeats a column")
    for key, ncols in (("A_pattern", nx), ("B_pattern", nu)):
        if key in spec:
            pattern = spec[key]
            require(isinstance(pattern, list) and len(pattern) == nx, key + ": one list per state row")
            for cols in pattern:
                require(isinstance(cols, list) and all(isinstance(c, int) and 0 <= c < ncols for c in cols),
                        key + " column out of range")
                require(len(set(cols)) == len(cols), key + " repeats a column")
    term = spec["terminal_rows"]
    if term["count"] > 0:
        require(len(term.get("bounds", [])) == term["count"], "terminal_rows.bounds per row")
        require(all(b in SIDES for b in term["bounds"]), "terminal_rows.bounds: " + str(SIDES))
    solver = spec["solver"]
    for key in ("max_iterations", "tol_stationarity", "tol_primal", "tol_gap",
                "cold_slack_floor", "cold_mu", "warm_slack_floor", "warm_mu",
                "new_contacts_slack_floor", "new_contacts_mu", "fraction_to_boundary", "pivot_floor", "dual_divergence",
                "certificate_tolerance"):
        require(key in solver, "solver misses '%s'" % key)
    require(1 <= solver["max_iterations"] <= 1000, "max_iterations in 1..1000")
    method = solver.get("method", "riccati")
    require(method in METHODS, "solver.method: one of " + str(sorted(METHODS)))
    if method == "condensed":
        require(spec["rows"]["count"] == 0 and spec["terminal_rows"]["count"] == 0,
                "solver.method condensed: input bounds only (no rows, no terminal rows)")
        require(spec["weights"].get("S", "zero") == "zero", "solver.method condensed: S must be zero")
        require(any(b != "none" for b in spec["input_bounds"]),
                "solver.method condensed: at least one input bound")
    restart = solver.get("warm_restart_iterations", 0)
    require(isinstance(restart, int) and 0 <= restart < solver["max_iterations"],
            "warm_restart_iterations: 0 (never) or an iteration count below max_iterations")


# ----------------------------------------------------------------------------------------
# Model of the stage, derived from the spec
# ----------------------------------------------------------------------------------------

class Stage:
    def __init__(self, spec, spec_rel):
        self.spec = spec
        self.spec_rel = spec_rel
        self.namespace = spec["namespace"]
        self.stem = self.namespace.split("::")[-1]
        self.N = spec["horizon"]
        self.nx = len(spec["states"])
        self.nu = len(spec["inputs"])
        rows = spec["rows"]
        self.nc = rows["count"]
        self.ncN = spec["terminal_rows"]["count"]
        self.Q = spec["weights"]["Q"]
        self.R = spec["weights"]["R"]
        self.S = spec["weights"]["S"]
        self.C = rows.get("C", "zero") if self.nc > 0 else "zero"
        self.D = rows.get("D", "zero") if self.nc > 0 else "zero"
        varies = spec.get("varies_per_step", {})
        self.varies = {m: bool(varies.get(m, True)) for m in ("A", "B", "c", "R", "S", "C", "D")}
        if self.D == "pattern":
            self.pattern = [list(cols) for cols in rows["D_pattern"]]
        elif self.D == "dense":
            self.pattern = [list(range(self.nu)) for _ in range(self.nc)]
        else:
            self.pattern = [[] for _ in range(self.nc)]
        # Declared sparsity of A_k and B_k (None: dense). Per state row, the nonzero columns.
        self.A_rows = self._sorted_pattern(spec.get("A_pattern"))
        self.B_rows = self._sorted_pattern(spec.get("B_pattern"))
        # Nonzeros of D in row-major order: (row, col) -> position in the packed array.
        self.nnz = [(r, c) for r in range(self.nc) for c in self.pattern[r]]
        self.nnz_index = {rc: i for i, rc in enumerate(self.nnz)}
        # Inequality sides per step: polytopic rows first, then inputs (extended row nc + i).
        self.sides = []
        for j, b in enumerate(rows.get("bounds", []) if self.nc > 0 else []):
            self.sides += self._sides_of(j, b)
        for i, b in enumerate(spec["input_bounds"]):
            self.sides += self._sides_of(self.nc + i, b)
        self.sidesN = []
        for j, b in enumerate(spec["terminal_rows"].get("bounds", []) if self.ncN > 0 else []):
            self.sidesN += self._sides_of(j, b)
        # Inputs that are fixed or free together (a swing foot's three forces); without
        # groups every input is its own. The free-input counts the groups allow are the sums
        # of their sizes over every subset: the Riccati step is instantiated for exactly those.
        groups = spec.get("input_groups") or [[i] for i in range(self.nu)]
        self.group_of = [0] * self.nu
        for g, members in enumerate(groups):
            for i in members:
                self.group_of[i] = g
        self.num_groups = len(groups)
        counts = {0}
        for members in groups:
            counts |= {c + len(members) for c in counts}
        self.free_counts = sorted(counts)

    @staticmethod
    def _sorted_pattern(pattern):
        return None if pattern is None else [sorted(cols) for cols in pattern]

    def A_cols(self):
        """Per column of A, its nonzero rows (sparse A only)."""
        return [[r for r in range(self.nx) if c in self.A_rows[r]] for c in range(self.nx)]

    def B_cols(self):
        """Per column of B, its nonzero rows (dense B: every row)."""
        if self.B_rows is None:
            return [list(range(self.nx)) for _ in range(self.nu)]
        return [[r for r in range(self.nx) if c in self.B_rows[r]] for c in range(self.nu)]

    @staticmethod
    def _sides_of(row, bounds):
        out = []
        if bounds in ("lower", "both"):
            out.append((row, False))
        if bounds in ("upper", "both"):
            out.append((row, True))
        return out

    @property
    def method(self):
        return self.spec["solver"].get("method", "riccati")

    def output_names(self):
        """Every file the generator writes for this stage, in a stable order."""
        names = ["%s_qp.hpp" % self.stem, "%s_qp.cpp" % self.stem]
        if self.method == "riccati":
            names += ["%s_qp_factor%d.cpp" % (self.stem, m) for m in self.free_counts]
        return names

    def member(self, name, k="k"):
        return "p.%s[%s]" % (name, k) if self.varies.get(name, True) else "p.%s" % name


# ----------------------------------------------------------------------------------------
# Code pieces
# ----------------------------------------------------------------------------------------

def cpp_list(values, per_line=16, indent="    "):
    items = [str(v) for v in values]
    lines = []
    for i in range(0, len(items), per_line):
        lines.append(indent + ", ".join(items[i:i + per_line]) + ",")
    return "\n".join(lines)


def cpp_strings(names):
    return ", ".join('"%s"' % n for n in names)


def problem_struct(st):
    n = []
    def arr(name, varies=True):
        return "%s[N]" % name if varies else name
    n.append("  VecX x0;  ///< initial state (x_0 is fixed to it)")
    n.append("  MatXX %s;  ///< dynamics x_{k+1} = A x_k + B u_k + c" % arr("A", st.varies["A"]))
    n.append("  MatXU %s;" % arr("B", st.varies["B"]))
    n.append("  VecX %s;" % arr("c", st.varies["c"]))
    if st.Q == "diagonal":
        n.append("  VecX Q[N + 1];  ///< diagonal of Q_k; Q[N] is the terminal weight")
    else:
        n.append("  MatXX Q[N + 1];  ///< Q_k (symmetric); Q[N] is the terminal weight")
    if st.R == "diagonal":
        n.append("  VecU %s;  ///< diagonal of R_k" % arr("R", st.varies["R"]))
    else:
        n.append("  MatUU %s;  ///< R_k (symmetric)" % arr("R", st.varies["R"]))
    if st.S == "dense":
        n.append("  MatXU %s;  ///< cross weight x'S u" % arr("S", st.varies["S"]))
    n.append("  VecX q[N + 1];")
    n.append("  VecU r[N];")
    if st.nc > 0:
        if st.C == "dense":
            n.append("  MatCX %s;  ///< state part of the rows" % arr("C", st.varies["C"]))
        if st.D == "pattern":
            n.append("  double %s[kDNonzeros];  ///< nonzeros of D_k, in kDRow/kDCol order"
                     % arr("D", st.varies["D"]))
        elif st.D == "dense":
            n.append("  MatCU %s;  ///< input part of the rows" % arr("D", st.varies["D"]))
        n.append("  double lb[N][nc];  ///< row bounds; |value| >= kNoBound means no bound")
        n.append("  double ub[N][nc];")
    n.append("  double lbu[N][nu];  ///< input bounds; lbu == ubu fixes the input")
    n.append("  double ubu[N][nu];")
    if st.ncN > 0:
        n.append("  MatCNX C_N;  ///< terminal rows lb_N <= C_N x_N <= ub_N")
        n.append("  double lb_N[nc_N];")
        n.append("  double ub_N[nc_N];")
    return "\n".join(n)


def valid_data_checks(st):
    """valid_data(): every value finite, and A_k, B_k zero outside a declared pattern. Each
    member is one pass over its values, an array of matrices included."""
    c = []
    def each(name):
        c.append("    if (!core::all_finite(p.%s)) return false;" % name)
    each("x0")
    for name, sparse in (("A", st.A_rows is not None), ("B", st.B_rows is not None)):
        if sparse:
            c.append("    if (!core::finite_in_pattern(p.%s, k%sOutside)) return false;" % (name, name))
        else:
            each(name)
    for name in ("c", "Q", "R"):
        each(name)
    if st.S == "dense":
        each("S")
    each("q")
    each("r")
    if st.nc > 0:
        if st.C == "dense":
            each("C")
        if st.D == "pattern":
            size = "N * kDNonzeros" if st.varies["D"] else "kDNonzeros"
            c.append("    if (!core::all_finite(&%s, %s)) return false;"
                     % ("p.D[0][0]" if st.varies["D"] else "p.D[0]", size))
        elif st.D == "dense":
            each("D")
        c.append("    if (!core::all_finite(&p.lb[0][0], N * nc)) return false;")
        c.append("    if (!core::all_finite(&p.ub[0][0], N * nc)) return false;")
    c.append("    if (!core::all_finite(&p.lbu[0][0], N * nu)) return false;")
    c.append("    if (!core::all_finite(&p.ubu[0][0], N * nu)) return false;")
    if st.ncN > 0:
        each("C_N")
        c.append("    if (!core::all_finite(p.lb_N, nc_N)) return false;")
        c.append("    if (!core::all_finite(p.ub_N, nc_N)) return false;")
    c.append("    return true;")
    return "\n".join(c)


def d_entry(st, r, c):
    return "d[%d]" % st.nnz_index[(r, c)]


def kernel_rows(st):
    """g = C x + D u for the nc polytopic rows."""
    if st.nc == 0:
        return ("  static void rows(const Problem&, int, const VecX&, const VecU&, double*) {}")
    out = ["  static void rows(const Problem& p, int k, const VecX& x, const VecU& u, double* g) {"]
    if st.D == "pattern":
        out.append("    const double* d = %s;" % st.member("D"))
        for r in range(st.nc):
            terms = ["%s * u(%d)" % (d_entry(st, r, c), c) for c in st.pattern[r]]
            out.append("    g[%d] = %s;" % (r, " + ".join(terms) if terms else "0.0"))
        if st.C == "dense":
            out.append("    Eigen::Map<VecC> gm(g);")
            out.append("    gm.noalias() += %s.lazyProduct(x);" % st.member("C"))
        else:
            out.append("    static_cast<void>(x);")
    else:
        out.append("    Eigen::Map<VecC> gm(g);")
        if st.C == "dense":
            out.append("    gm.noalias() = %s.lazyProduct(x);" % st.member("C"))
        else:
            out.append("    static_cast<void>(x);")
            out.append("    gm.setZero();")
        if st.D == "dense":
            out.append("    gm.noalias() += %s.lazyProduct(u);" % st.member("D"))
        else:
            out.append("    static_cast<void>(u);")
        if st.C != "dense" and st.D != "dense":
            out.append("    static_cast<void>(p);")
            out.append("    static_cast<void>(k);")
    out.append("  }")
    return "\n".join(out)


def kernel_rows_transpose(st):
    """gx += C'y, gu += D'y."""
    if st.nc == 0:
        return "  static void rows_transpose(const Problem&, int, const double*, VecX&, VecU&) {}"
    out = ["  static void rows_transpose(const Problem& p, int k, const double* y, VecX& gx,",
           "                             VecU& gu) {"]
    if st.C == "dense" or st.D == "dense":
        out.append("    const Eigen::Map<const VecC> ym(y);")
    if st.C == "dense":
        out.append("    gx.noalias() += %s.transpose().lazyProduct(ym);" % st.member("C"))
    else:
        out.append("    static_cast<void>(gx);")
    if st.D == "pattern":
        out.append("    const double* d = %s;" % st.member("D"))
        for c in range(st.nu):
            terms = ["%s * y[%d]" % (d_entry(st, r, c), r)
                     for r in range(st.nc) if c in st.pattern[r]]
            if terms:
                out.append("    gu(%d) += %s;" % (c, " + ".join(terms)))
    elif st.D == "dense":
        out.append("    gu.noalias() += %s.transpose().lazyProduct(ym);" % st.member("D"))
    else:
        out.append("    static_cast<void>(gu);")
    out.append("  }")
    return "\n".join(out)


def kernel_rows_hessian_uu(st):
    """Huu += D' diag(w) D, on the pattern."""
    if st.nc == 0 or st.D == "zero":
        return ("  template <class MatU>\n"
                "  static void rows_hessian_uu(const Problem&, int, const double*, MatU&) {}")
    out = ["  template <class MatU>",
           "  static void rows_hessian_uu(const Problem& p, int k, const double* w, MatU& H) {"]
    if st.D == "pattern":
        out.append("    const double* d = %s;" % st.member("D"))
        for a in range(st.nu):
            for b in range(a, st.nu):
                terms = []
                for r in range(st.nc):
                    if a in st.pattern[r] and b in st.pattern[r]:
                        if a == b:
                            terms.append("w[%d] * %s * %s" % (r, d_entry(st, r, a), d_entry(st, r, a)))
                        else:
                            terms.append("w[%d] * %s * %s" % (r, d_entry(st, r, a), d_entry(st, r, b)))
                if not terms:
                    continue
                if a == b:
                    out.append("    H(%d, %d) += %s;" % (a, a, " + ".join(terms)))
                else:
                    out.append("    {")
                    out.append("      const double t = %s;" % " + ".join(terms))
                    out.append("      H(%d, %d) += t;" % (a, b))
                    out.append("      H(%d, %d) += t;" % (b, a))
                    out.append("    }")
    else:
        out.append("    const MatCU& D = %s;" % st.member("D"))
        out.append("    MatCU WD;")
        out.append("    for (int j = 0; j < nc; ++j) WD.row(j) = w[j] * D.row(j);")
        out.append("    H.noalias() += D.transpose().lazyProduct(WD);")
    out.append("  }")
    return "\n".join(out)


def kernel_cross_hessian(st):
    """*Pk += C'WC (when Pk is given), Hxu += S + C'WD."""
    has = st.S == "dense" or st.C == "dense"
    if not has:
        return ("  template <class MatXXT, class MatXUT>\n"
                "  static void cross_hessian(const Problem&, int, const double*, MatXXT*, MatXUT&) {}")
    out = ["  template <class MatXXT, class MatXUT>",
           "  static void cross_hessian(const Problem& p, int k, const double* w, MatXXT* Pk,",
           "                            MatXUT& Hxu) {"]
    if st.S == "dense":
        out.append("    Hxu += %s;" % st.member("S"))
    if st.C == "dense":
        out.append("    const MatCX& C = %s;" % st.member("C"))
        out.append("    MatCX WC;")
        out.append("    for (int j = 0; j < nc; ++j) WC.row(j) = w[j] * C.row(j);")
        out.append("    if (Pk != nullptr) Pk->noalias() += C.transpose().lazyProduct(WC);")
        if st.D == "dense":
            out.append("    Hxu.noalias() += WC.transpose().lazyProduct(%s);" % st.member("D"))
        elif st.D == "pattern":
            out.append("    const double* d = %s;" % st.member("D"))
            for (r, c) in st.nnz:
                out.append("    Hxu.col(%d) += %s * WC.row(%d).transpose();" % (c, d_entry(st, r, c), r))
    else:
        out.append("    static_cast<void>(w);")
        out.append("    static_cast<void>(Pk);")
    out.append("  }")
    return "\n".join(out)


def kernel_row_uses_free(st):
    if st.nc == 0:
        return "  static bool row_uses_free(const Problem&, int, int, const bool*) { return false; }"
    out = ["  static bool row_uses_free(const Problem& p, int k, int j, const bool* is_free) {"]
    if st.C == "dense":
        out.append("    const MatCX& C = %s;" % st.member("C"))
        out.append("    for (int i = 0; i < nx; ++i) {")
        out.append("      if (C(j, i) != 0.0) return true;")
        out.append("    }")
    if st.D == "pattern":
        out.append("    const double* d = %s;" % st.member("D"))
        out.append("    switch (j) {")
        for r in range(st.nc):
            terms = ["(is_free[%d] && %s != 0.0)" % (c, d_entry(st, r, c)) for c in st.pattern[r]]
            out.append("      case %d:" % r)
            out.append("        return %s;" % (" || ".join(terms) if terms else "false"))
        out.append("      default:")
        out.append("        return false;")
        out.append("    }")
    elif st.D == "dense":
        out.append("    const MatCU& D = %s;" % st.member("D"))
        out.append("    for (int i = 0; i < nu; ++i) {")
        out.append("      if (is_free[i] && D(j, i) != 0.0) return true;")
        out.append("    }")
        out.append("    return false;")
    else:
        if st.C != "dense":
            out.append("    static_cast<void>(p);")
            out.append("    static_cast<void>(k);")
            out.append("    static_cast<void>(j);")
        out.append("    static_cast<void>(is_free);")
        out.append("    return false;")
    out.append("  }")
    return "\n".join(out)


def kernels_terminal(st):
    if st.ncN == 0:
        return "\n".join([
            "  static void rows_N(const Problem&, const VecX&, double*) {}",
            "  static void rows_transpose_N(const Problem&, const double*, VecX&) {}",
            "  template <class MatXXT>",
            "  static void rows_hessian_N(const Problem&, const double*, MatXXT&) {}",
            "  static double terminal_lower(const Problem&, int) { return -kNoBound; }",
            "  static double terminal_upper(const Problem&, int) { return kNoBound; }",
        ])
    return "\n".join([
        "  static void rows_N(const Problem& p, const VecX& x, double* g) {",
        "    Eigen::Map<VecCN> gm(g);",
        "    gm.noalias() = p.C_N.lazyProduct(x);",
        "  }",
        "  static void rows_transpose_N(const Problem& p, const double* y, VecX& gx) {",
        "    gx.noalias() += p.C_N.transpose().lazyProduct(Eigen::Map<const VecCN>(y));",
        "  }",
        "  template <class MatXXT>",
        "  static void rows_hessian_N(const Problem& p, const double* w, MatXXT& H) {",
        "    MatCNX WC;",
        "    for (int j = 0; j < nc_N; ++j) WC.row(j) = w[j] * p.C_N.row(j);",
        "    H.noalias() += p.C_N.transpose().lazyProduct(WC);",
        "  }",
        "  static double terminal_lower(const Problem& p, int j) { return p.lb_N[j]; }",
        "  static double terminal_upper(const Problem& p, int j) { return p.ub_N[j]; }",
    ])


def kernels_cost(st):
    Rm = st.member("R")
    out = []
    # Gradient of the stage cost.
    out.append("  static void cost_gradient(const Problem& p, int k, const VecX& x, const VecU& u,")
    out.append("                            VecX& gx, VecU& gu) {")
    if st.Q == "diagonal":
        out.append("    gx = p.Q[k].cwiseProduct(x) + p.q[k];")
    else:
        out.append("    gx = p.q[k];")
        out.append("    gx.noalias() += p.Q[k].lazyProduct(x);")
    if st.R == "diagonal":
        out.append("    gu = %s.cwiseProduct(u) + p.r[k];" % Rm)
    else:
        out.append("    gu = p.r[k];")
        out.append("    gu.noalias() += %s.lazyProduct(u);" % Rm)
    if st.S == "dense":
        out.append("    gx.noalias() += %s.lazyProduct(u);" % st.member("S"))
        out.append("    gu.noalias() += %s.transpose().lazyProduct(x);" % st.member("S"))
    out.append("  }")
    out.append("  static void cost_gradient_N(const Problem& p, const VecX& x, VecX& gx) {")
    if st.Q == "diagonal":
        out.append("    gx = p.Q[N].cwiseProduct(x) + p.q[N];")
    else:
        out.append("    gx = p.q[N];")
        out.append("    gx.noalias() += p.Q[N].lazyProduct(x);")
    out.append("  }")
    # Value of the stage cost.
    qx = "x.dot(p.Q[k].cwiseProduct(x))" if st.Q == "diagonal" else "x.dot(p.Q[k] * x)"
    ru = ("u.dot(%s.cwiseProduct(u))" % Rm) if st.R == "diagonal" else ("u.dot(%s * u)" % Rm)
    out.append("  static double cost_value(const Problem& p, int k, const VecX& x, const VecU& u) {")
    expr = "0.5 * %s + 0.5 * %s + p.q[k].dot(x) + p.r[k].dot(u)" % (qx, ru)
    if st.S == "dense":
        expr += " + x.dot(%s * u)" % st.member("S")
    out.append("    return %s;" % expr)
    out.append("  }")
    qxN = qx.replace("[k]", "[N]")
    out.append("  static double cost_value_N(const Problem& p, const VecX& x) {")
    out.append("    return 0.5 * %s + p.q[N].dot(x);" % qxN)
    out.append("  }")
    # Hessian pieces for the Riccati recursion.
    out.append("  template <class MatXXT>")
    out.append("  static void add_state_weight(const Problem& p, int k, MatXXT& H) {")
    out.append("    H.diagonal() += p.Q[k];" if st.Q == "diagonal" else "    H += p.Q[k];")
    out.append("  }")
    out.append("  static void state_weight_times(const Problem& p, int k, const VecX& v, VecX& out) {")
    out.append("    out += p.Q[k].cwiseProduct(v);" if st.Q == "diagonal"
               else "    out.noalias() += p.Q[k].lazyProduct(v);")
    out.append("  }")
    out.append("  template <class MatM>")
    out.append("  static void add_input_weight_free(const Problem& p, int k, const std::int8_t* free_index,")
    out.append("                                    int m, MatM& H) {")
    if st.R == "diagonal":
        out.append("    const VecU& R = %s;" % Rm)
        out.append("    for (int a = 0; a < m; ++a) H(a, a) += R(free_index[a]);")
    else:
        out.append("    const MatUU& R = %s;" % Rm)
        out.append("    for (int a = 0; a < m; ++a) {")
        out.append("      for (int b = 0; b < m; ++b) H(a, b) += R(free_index[a], free_index[b]);")
        out.append("    }")
    if not st.varies["R"]:
        out.append("    static_cast<void>(k);")
    out.append("  }")
    if st.S == "dense":
        out.append("  static void cross_weight_times(const Problem& p, int k, const VecU& du, VecX& out) {")
        out.append("    out.noalias() += %s.lazyProduct(du);" % st.member("S"))
        out.append("  }")
    else:
        out.append("  static void cross_weight_times(const Problem&, int, const VecU&, VecX&) {}")
    return "\n".join(out)


def sum_terms(terms):
    return " + ".join(terms) if terms else "0.0"


def kernels_dynamics(st):
    """Products with A_k and B_k: straight-line code on the declared patterns, or dense."""
    out = []
    A = "A(p, k)"
    sparse_a = st.A_rows is not None
    sparse_b = st.B_rows is not None
    out.append("  static constexpr bool kSparseA = %s;  ///< A_k has a declared pattern"
               % ("true" if sparse_a else "false"))
    out.append("  static constexpr bool kSparseB = %s;  ///< B_k has a declared pattern"
               % ("true" if sparse_b else "false"))
    # Masks in column-major order (Eigen's storage), one column per line: all bits but the
    # sign where the pattern declares a zero, none inside it. valid_data() ANDs them with the
    # data's bits: anything left is a nonzero outside the pattern, which is BadInput.
    outside = "0x7FFFFFFFFFFFFFFFu"
    a_mask = [[outside if (sparse_a and c not in st.A_rows[r]) else "0u" for r in range(st.nx)]
              for c in range(st.nx)]
    b_mask = [[outside if (sparse_b and c not in st.B_rows[r]) else "0u" for r in range(st.nx)]
              for c in range(st.nu)]
    out.append("  static constexpr std::uint64_t kAOutside[nx * nx] = {\n%s\n  };"
               % "\n".join(cpp_list(col, st.nx, "      ") for col in a_mask))
    out.append("  static constexpr std::uint64_t kBOutside[nx * nu] = {\n%s\n  };"
               % "\n".join(cpp_list(col, st.nx, "      ") for col in b_mask))
    # B by columns (compressed): the rows of column i are kBRow[kBColStart[i] .. kBColStart[i+1]).
    b_cols = st.B_cols()
    starts = [0]
    rows = []
    for cols in b_cols:
        rows += cols
        starts.append(len(rows))
    out.append("  static constexpr int kBNonzeros = %d;" % len(rows))
    out.append("  static constexpr std::int16_t kBColStart[nu + 1] = {\n%s\n  };"
               % cpp_list(starts, 16, "      "))
    out.append("  static constexpr std::int16_t kBRow[%d] = {\n%s\n  };"
               % (max(len(rows), 1), cpp_list(rows or [0], 16, "      ")))

    # y += A x
    out.append("  static void A_times_add(const Problem& p, int k, const VecX& x, VecX& y) {")
    if sparse_a:
        out.append("    const MatXX& a = %s;" % A)
        for r in range(st.nx):
            terms = ["a(%d, %d) * x(%d)" % (r, c, c) for c in st.A_rows[r]]
            if terms:
                out.append("    y(%d) += %s;" % (r, sum_terms(terms)))
    else:
        out.append("    y.noalias() += %s.lazyProduct(x);" % A)
    out.append("  }")
    # y += A' v
    out.append("  static void At_times_add(const Problem& p, int k, const VecX& v, VecX& y) {")
    if sparse_a:
        out.append("    const MatXX& a = %s;" % A)
        for c, rws in enumerate(st.A_cols()):
            terms = ["a(%d, %d) * v(%d)" % (r, c, r) for r in rws]
            if terms:
                out.append("    y(%d) += %s;" % (c, sum_terms(terms)))
    else:
        out.append("    y.noalias() += %s.transpose().lazyProduct(v);" % A)
    out.append("  }")
    # out = P A (columns of P scaled and summed: vectorised)
    out.append("  /// out = P A.")
    out.append("  template <class MP, class MO>")
    out.append("  static void P_times_A(const Problem& p, int k, const MP& P, MO& out) {")
    if sparse_a:
        out.append("    const MatXX& a = %s;" % A)
        for c, rws in enumerate(st.A_cols()):
            if rws:
                out.append("    out.col(%d) = %s;" % (c, " + ".join("P.col(%d) * a(%d, %d)" % (r, r, c) for r in rws)))
            else:
                out.append("    out.col(%d).setZero();" % c)
    else:
        out.append("    core::mul_nn(P, %s, out);" % A)
    out.append("  }")
    # C += A'M where A'M is known to be symmetric (M = P A): the lower triangle is what counts.
    out.append("  /// Lower triangle of C + A'M, for M = P A with P symmetric (A'M symmetric). A sparse")
    out.append("  /// A computes it as C + (A'M)' = C + M'A by scaled columns of M', lower parts only.")
    out.append("  template <class MM, class MC>")
    out.append("  static void add_At_M_lower(const Problem& p, int k, const MM& M, MC& C) {")
    if sparse_a:
        out.append("    const MatXX& a = %s;" % A)
        # T = M' by a plain loop: GCC 12 at -O1 with asserts on (the asan preset) reports the
        # Eigen expression `const MatXX T = M.transpose()` as "may be used uninitialized" inside
        # Eigen's aliasing check, a false positive that -Werror turns into a failed build.
        out.append("    MatXX T;")
        out.append("    for (int j = 0; j < nx; ++j) {")
        out.append("      for (int i = 0; i < nx; ++i) T(i, j) = M(j, i);")
        out.append("    }")
        for c, rws in enumerate(st.A_cols()):
            if rws:
                out.append("    C.col(%d).template tail<%d>() += %s;" % (
                    c, st.nx - c, " + ".join("T.col(%d).template tail<%d>() * a(%d, %d)" % (r, st.nx - c, r, c)
                                             for r in rws)))
    else:
        out.append("    core::mul_tn_add_lower(%s, M, C);" % A)
    out.append("  }")
    # out = A' M for an nx x m block M
    out.append("  /// out = A'M (M: nx rows, any number of columns).")
    out.append("  template <class MM, class MO>")
    out.append("  static void At_times(const Problem& p, int k, const MM& M, MO& out) {")
    if sparse_a:
        out.append("    const MatXX& a = %s;" % A)
        out.append("    for (int j = 0; j < MM::ColsAtCompileTime; ++j) {")
        for c, rws in enumerate(st.A_cols()):
            out.append("      out(%d, j) = %s;" % (c, sum_terms(["a(%d, %d) * M(%d, j)" % (r, c, r) for r in rws])))
        out.append("    }")
    else:
        out.append("    core::mul_tn(%s, M, out);" % A)
    out.append("  }")
    if st.method == "condensed":
        # The condensing's propagation of B's columns through A': with a row-major M each
        # row is one packet, so the sums run on packets, not on single entries.
        out.append("  /// out = A'M by rows (for a row-major M: each row a packet).")
        out.append("  template <class MM, class MO>")
        out.append("  static void At_times_rows(const Problem& p, int k, const MM& M, MO& out) {")
        if sparse_a:
            out.append("    const MatXX& a = %s;" % A)
            for c, rws in enumerate(st.A_cols()):
                out.append("    out.row(%d) = %s;" % (c, sum_terms(["a(%d, %d) * M.row(%d)" % (r, c, r) for r in rws])))
        else:
            out.append("    out.noalias() = %s.transpose().lazyProduct(M);" % A)
        out.append("  }")
    # y += B u
    out.append("  static void B_times_add(const Problem& p, int k, const VecU& u, VecX& y) {")
    if sparse_b:
        out.append("    const MatXU& b = B(p, k);")
        for r in range(st.nx):
            terms = ["b(%d, %d) * u(%d)" % (r, c, c) for c in st.B_rows[r]]
            if terms:
                out.append("    y(%d) += %s;" % (r, sum_terms(terms)))
    else:
        out.append("    y.noalias() += B(p, k).lazyProduct(u);")
    out.append("  }")
    # y += B' v
    out.append("  static void Bt_times_add(const Problem& p, int k, const VecX& v, VecU& y) {")
    if sparse_b:
        out.append("    const MatXU& b = B(p, k);")
        for c, rws in enumerate(b_cols):
            terms = ["b(%d, %d) * v(%d)" % (r, c, r) for r in rws]
            if terms:
                out.append("    y(%d) += %s;" % (c, sum_terms(terms)))
    else:
        out.append("    y.noalias() += B(p, k).transpose().lazyProduct(v);")
    out.append("  }")
    return "\n".join(out)


def accessors(st):
    out = []
    for name, typ in (("A", "MatXX"), ("B", "MatXU"), ("c", "VecX")):
        if st.varies[name]:
            out.append("  static const %s& %s(const Problem& p, int k) { return p.%s[k]; }"
                       % (typ, name, name))
        else:
            out.append("  static const %s& %s(const Problem& p, int) { return p.%s; }"
                       % (typ, name, name))
    out.append("  static const VecX& x0(const Problem& p) { return p.x0; }")
    out.append("  static const VecX& q(const Problem& p, int k) { return p.q[k]; }  ///< k = 0..N")
    out.append("  static const VecU& r(const Problem& p, int k) { return p.r[k]; }")
    if st.nc > 0:
        out.append("  static double row_lower(const Problem& p, int k, int j) { return p.lb[k][j]; }")
        out.append("  static double row_upper(const Problem& p, int k, int j) { return p.ub[k][j]; }")
    else:
        out.append("  static double row_lower(const Problem&, int, int) { return -kNoBound; }")
        out.append("  static double row_upper(const Problem&, int, int) { return kNoBound; }")
    out.append("  static double input_lower(const Problem& p, int k, int i) { return p.lbu[k][i]; }")
    out.append("  static double input_upper(const Problem& p, int k, int i) { return p.ubu[k][i]; }")
    return "\n".join(out)


def side_arrays(prefix, sides):
    n = len(sides)
    rows = [r for r, _ in sides] or [0]
    upper = [("true" if u else "false") for _, u in sides] or ["false"]
    return "\n".join([
        "  static constexpr int kNumSides%s = %d;" % (prefix, n),
        "  static constexpr std::int16_t kSideRow%s[%d] = {\n%s\n  };"
        % (prefix, max(n, 1), cpp_list(rows, 16, "      ")),
        "  static constexpr bool kSideUpper%s[%d] = {\n%s\n  };"
        % (prefix, max(n, 1), cpp_list(upper, 8, "      ")),
    ])


def pattern_block(st):
    if st.nc == 0:
        return "// No polytopic rows."
    if st.D != "pattern":
        return "// D_k is %s (%d x %d)." % (st.D, st.nc, st.nu)
    nnz = len(st.nnz)
    return "\n".join([
        "/// Sparsity pattern of D_k: nonzero i sits at row kDRow[i], column kDCol[i]; Problem::D",
        "/// holds the values in this order. Entries outside the pattern are zero by construction.",
        "inline constexpr int kDNonzeros = %d;" % nnz,
        "inline constexpr int kDRow[kDNonzeros] = {\n%s\n};" % cpp_list([r for r, _ in st.nnz]),
        "inline constexpr int kDCol[kDNonzeros] = {\n%s\n};" % cpp_list([c for _, c in st.nnz]),
        "",
        "/// Position of D(row, col) in Problem::D[k], or -1 when outside the pattern.",
        "constexpr int d_index(int row, int col) {",
        "  for (int i = 0; i < kDNonzeros; ++i) {",
        "    if (kDRow[i] == row && kDCol[i] == col) return i;",
        "  }",
        "  return -1;",
        "}",
    ])


def index_structs(spec):
    """Named indices of the states and inputs, so that no consumer writes a literal index."""
    out = []
    for struct, names, what in (("StateIndex", spec["states"], "state"), ("InputIndex", spec["inputs"], "input")):
        for n in names:
            require(n.isidentifier(), "%s name '%s' is not an identifier" % (what, n))
        out.append("/// Index of each %s in the vectors of this stage, named as in the spec." % what)
        out.append("struct %s {" % struct)
        out += ["  static constexpr int %s = %d;" % (n, i) for i, n in enumerate(names)]
        out.append("};")
    return "\n".join(out)


def input_groups_block(st):
    counts = ", ".join(str(m) for m in st.free_counts)
    return "\n".join([
        "  // Inputs that are fixed or free together: input i is in group kInputGroup[i]. Fixing",
        "  // part of a group is BadInput. The Riccati step exists for the free-input counts the",
        "  // groups allow (FreeCounts), each compiled in its own file.",
        "  static constexpr int kNumInputGroups = %d;" % st.num_groups,
        "  static constexpr std::int8_t kInputGroup[nu] = {\n%s\n  };"
        % cpp_list(st.group_of, 16, "      "),
        "  using FreeCounts = std::index_sequence<%s>;" % counts,
    ])


def factor_instantiation(st, m, extern):
    """The explicit instantiation (declaration or definition) of the Riccati step for m free inputs."""
    ns = st.namespace
    return ("%stemplate bool ::locopush::mpc::core::RiccatiIpm<%s::Structure>::factor_step<%d>(\n"
            "    const %s::Problem&, int, const %s::MatXX&, %s::MatXX&, bool);"
            % ("extern " if extern else "", ns, m, ns, ns, ns))


def render(st, template_dir):
    spec = st.spec
    solver = spec["solver"]
    has_cross = st.S == "dense" or st.C == "dense"
    subs = {
        "banner": "// generated from %s by %s, do not edit." % (st.spec_rel, GENERATOR),
        "comment": "// " + spec.get("comment", st.stem),
        "namespace": st.namespace,
        "stem": st.stem,
        "N": str(st.N),
        "nx": str(st.nx),
        "nu": str(st.nu),
        "nc": str(st.nc),
        "nc_N": str(st.ncN),
        "dt": number(spec["dt"]),
        "state_names": cpp_strings(spec["states"]),
        "input_names": cpp_strings(spec["inputs"]),
        "index_structs": index_structs(spec),
        "pattern_block": pattern_block(st),
        "vec_c": ("using VecC = Eigen::Matrix<double, nc, 1>;\n"
                  "using MatCX = Eigen::Matrix<double, nc, nx>;\n"
                  "using MatCU = Eigen::Matrix<double, nc, nu>;") if st.nc > 0 else "",
        "vec_cn": ("using VecCN = Eigen::Matrix<double, nc_N, 1>;\n"
                   "using MatCNX = Eigen::Matrix<double, nc_N, nx>;") if st.ncN > 0 else "",
        "problem_members": problem_struct(st),
        "max_iterations": str(solver["max_iterations"]),
        "warm_restart_iterations": str(solver.get("warm_restart_iterations", 0)),
        "tol_stationarity": number(solver["tol_stationarity"]),
        "tol_primal": number(solver["tol_primal"]),
        "tol_gap": number(solver["tol_gap"]),
        "cold_slack_floor": number(solver["cold_slack_floor"]),
        "cold_mu": number(solver["cold_mu"]),
        "warm_slack_floor": number(solver["warm_slack_floor"]),
        "warm_mu": number(solver["warm_mu"]),
        "new_contacts_slack_floor": number(solver["new_contacts_slack_floor"]),
        "new_contacts_mu": number(solver["new_contacts_mu"]),
        "fraction_to_boundary": number(solver["fraction_to_boundary"]),
        "pivot_floor": number(solver["pivot_floor"]),
        "dual_divergence": number(solver["dual_divergence"]),
        "certificate_tolerance": number(solver["certificate_tolerance"]),
        "has_cross": "true" if has_cross else "false",
        "has_state_rows": "true" if st.C == "dense" else "false",
        "sides": side_arrays("", st.sides),
        "sides_N": side_arrays("N", st.sidesN),
        "accessors": accessors(st),
        "valid_data_checks": valid_data_checks(st),
        "kernels_cost": kernels_cost(st),
        "kernels_dynamics": kernels_dynamics(st),
        "kernel_rows": kernel_rows(st),
        "kernel_rows_transpose": kernel_rows_transpose(st),
        "kernel_rows_hessian_uu": kernel_rows_hessian_uu(st),
        "kernel_cross_hessian": kernel_cross_hessian(st),
        "kernel_row_uses_free": kernel_row_uses_free(st),
        "kernels_terminal": kernels_terminal(st),
        "workspace_budget": str(spec["workspace_budget_bytes"]),
        "input_groups": input_groups_block(st),
        "factor_externs": ("// The Riccati step per free-input count, each defined in %s_qp_factor<M>.cpp.\n" % st.stem +
                           "\n".join(factor_instantiation(st, m, True) for m in st.free_counts)
                           if st.method == "riccati" else ""),
        "core_header": METHODS[st.method][0],
        "core_class": METHODS[st.method][1],
        "core_description": (
            "the algorithm is locopush::mpc::core::RiccatiIpm (mpc/riccati_ipm.hpp), run on\n"
            "// the Structure kernels below" if st.method == "riccati" else
            "the algorithm is locopush::mpc::core::CondensedIpm (mpc/condensed_ipm.hpp): the\n"
            "// states are eliminated with the Structure kernels below and the iterations run on the\n"
            "// inputs alone"),
    }
    def template(name):
        with open(os.path.join(template_dir, name), "r", encoding="utf-8") as f:
            return string.Template(f.read())
    outputs = {
        "%s_qp.hpp" % st.stem: template("qp.hpp.in").substitute(subs),
        "%s_qp.cpp" % st.stem: template("qp.cpp.in").substitute(subs),
    }
    factor = template("qp_factor.cpp.in")
    for m in (st.free_counts if st.method == "riccati" else []):
        outputs["%s_qp_factor%d.cpp" % (st.stem, m)] = factor.substitute(
            subs, m=str(m), instantiation=factor_instantiation(st, m, False))
    assert sorted(outputs) == sorted(st.output_names())
    return outputs


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spec", required=True, help="JSON spec of the stage")
    parser.add_argument("--repo-root", required=True, help="for the banner's relative path")
    parser.add_argument("--out-dir", help="where the generated files go")
    parser.add_argument("--list-outputs", action="store_true",
                        help="print the names of the files this spec gives and write nothing")
    args = parser.parse_args(argv)
    if not args.list_outputs and not args.out_dir:
        parser.error("--out-dir is required unless --list-outputs is given")
    try:
        spec, _chain = load_spec(args.spec)
        check_spec(spec)
    except (OSError, ValueError, SpecError) as err:
        print("generate_qp.py: %s: %s" % (args.spec, err), file=sys.stderr)
        return 1
    rel = os.path.relpath(os.path.abspath(args.spec), os.path.abspath(args.repo_root))
    stage = Stage(spec, rel.replace(os.sep, "/"))
    if args.list_outputs:
        print("\n".join(stage.output_names()))
        return 0
    template_dir = os.path.join(os.path.dirname(os.path.abspath(__file__)), "templates")
    outputs = render(stage, template_dir)
    os.makedirs(args.out_dir, exist_ok=True)
    for name in sorted(outputs):
        path = os.path.join(args.out_dir, name)
        with open(path, "w", encoding="utf-8", newline="\n") as f:
            f.write(outputs[name])
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
