//! One tick of the chain estimator (issue 21, the module docs of
//! [`super`]): the measurement checked, the start, the prior's rows, the
//! cost and the normal equations, the projected Gauss-Newton solve with
//! its kinks and bounds, and the posterior that becomes the next tick's
//! prior.

#![allow(clippy::needless_range_loop)]

use super::dense::{cholesky, constrained_step, lower_inverse, lu_solve};
use super::*;

impl Model<'_> {
    /// The measurement checked against the chain.
    pub(super) fn check(&self, m: &ChainMeasurement) -> Result<Readings, ChainEstimateError> {
        let l = self.layout;
        let n = l.n;
        let count = |what, got: usize| {
            if got == n {
                Ok(())
            } else {
                Err(ChainEstimateError::SegmentCount {
                    what,
                    expected: n,
                    got,
                })
            }
        };
        count("lengths", m.lengths.len())?;
        if let Some(v) = m.valid {
            count("valid", v.len())?;
        }
        if let Some(p) = m.pressures {
            count("pressures", p.len())?;
        }
        let mut r = Readings {
            lengths: [[0.0; MAX_PATHS]; MAX_SEGMENTS],
            valid: [[false; MAX_PATHS]; MAX_SEGMENTS],
            measured: None,
        };
        for i in 0..n {
            let ns = l.n_sensors[i];
            let values = |what, got: usize| {
                if got == ns {
                    Ok(())
                } else {
                    Err(ChainEstimateError::ValueCount {
                        segment: i,
                        what,
                        expected: ns,
                        got,
                    })
                }
            };
            let lengths = m.lengths[i];
            values("lengths", lengths.len())?;
            match m.valid.map(|v| v[i]) {
                Some(v) => {
                    values("valid", v.len())?;
                    r.valid[i][..ns].copy_from_slice(v);
                }
                None => r.valid[i][..ns].fill(true),
            }
            for (j, &value) in lengths.iter().enumerate() {
                if r.valid[i][j] && !(value.is_finite() && value > 0.0) {
                    return Err(ChainEstimateError::BadLength {
                        segment: i,
                        sensor: j,
                        value,
                    });
                }
                r.lengths[i][j] = value;
            }
        }
        if let Some(p) = m.pressures {
            let mut u = [0.0; MAX_LATENT];
            for i in 0..n {
                let na = l.n_actuators[i];
                if p[i].len() != na {
                    return Err(ChainEstimateError::ValueCount {
                        segment: i,
                        what: "pressures",
                        expected: na,
                        got: p[i].len(),
                    });
                }
                for (a, &value) in p[i].iter().enumerate() {
                    if !(value.is_finite() && value >= 0.0) {
                        return Err(ChainEstimateError::BadPressure {
                            segment: i,
                            actuator: a,
                            value,
                        });
                    }
                    u[l.slot_of[i][a]] = value / l.p_max[i];
                }
            }
            r.measured = Some(u);
        }
        Ok(r)
    }

    /// The full point's states and per-segment pressures (Pa).
    pub(super) fn unpack(
        &self,
        full: &Vector,
    ) -> ([State; MAX_SEGMENTS], [[f64; MAX_PATHS]; MAX_SEGMENTS]) {
        let l = self.layout;
        let states = core::array::from_fn(|i| {
            State::new(
                full[4 * i],
                full[4 * i + 1],
                full[4 * i + 2],
                full[4 * i + 3],
            )
        });
        let mut p = [[0.0; MAX_PATHS]; MAX_SEGMENTS];
        for i in 0..l.n {
            for a in 0..l.n_actuators[i] {
                p[i][a] = full[CHAIN_DIM + l.slot_of[i][a]] * l.p_max[i];
            }
        }
        (states, p)
    }

    /// The chain's equilibrium ([`Chain::solve`], from straight) under the
    /// scaled pressures of the full point `full`, its states written into
    /// `full` (the pinned straight state where the solve fails); with the
    /// paths and the evaluations it took.
    pub(super) fn equilibrium(
        &self,
        full: &mut Vector,
    ) -> (Option<[[PathState; MAX_PATHS]; MAX_SEGMENTS]>, u32) {
        let l = self.layout;
        let n = l.n;
        let (_, p) = self.unpack(full);
        let rows: [&[f64]; MAX_SEGMENTS] = core::array::from_fn(|i| &p[i][..l.n_actuators[i]]);
        let eq = self.chain.solve(
            &rows[..n],
            &self.memory[..n],
            None,
            &self.settings.mechanics,
        );
        let (states, paths, evaluations) = match eq {
            Ok(e) if e.states().iter().all(|q| q.is_finite()) => {
                (e.states, Some(e.paths), e.report.evaluations)
            }
            _ => ([State::STRAIGHT; MAX_SEGMENTS], None, 0),
        };
        for i in 0..n {
            let q = self.chain.links()[i].segment.features().pin(states[i]);
            full[4 * i..4 * i + 4].copy_from_slice(&q.to_array());
        }
        (paths, evaluations)
    }

    /// Latent pressures below their actuator's threshold (seed 000 eq.
    /// 10's polynomial at zero: slack, no gradient in the pressure) put
    /// just on it, where the sensors see the actuator begin to pull (as the
    /// single segment's estimator starts them).
    pub(super) fn lift_to_thresholds(
        &self,
        full: &mut Vector,
        paths: &[[PathState; MAX_PATHS]; MAX_SEGMENTS],
    ) {
        let l = self.layout;
        for i in 0..l.n {
            let seg = &self.chain.links()[i].segment;
            for a in 0..l.n_actuators[i] {
                let s = CHAIN_DIM + l.slot_of[i][a];
                if let Some(t) = threshold_pressure(seg, a, &paths[i]) {
                    let t = t / l.p_max[i] * (1.0 + 1e-6);
                    if full[s] < t && t <= 1.0 {
                        full[s] = t;
                    }
                }
            }
        }
    }

    /// The tick's unknowns and prior (module docs) into the workspace, its
    /// start (a full point) and the interface splits' guess, with the
    /// evaluations of a cold start's equilibrium. False where the prior's
    /// covariance is not positive definite.
    #[allow(clippy::type_complexity)]
    pub(super) fn tick(
        &self,
        r: &Readings,
        ws: &mut Workspace,
    ) -> (
        bool,
        Vector,
        Option<[[PathState; MAX_PATHS]; MAX_SEGMENTS]>,
        u32,
    ) {
        let l = self.layout;
        let s = self.settings;
        let latent = r.measured.is_none();
        let t = &mut ws.tick;
        *t = Tick::EMPTY;
        for f in 0..4 * l.n {
            if l.free[f] {
                t.idx[t.nx] = f;
                t.pos[f] = Some(t.nx);
                if f % 4 == 2 {
                    t.lower[t.nx] = 1e-3;
                }
                t.nx += 1;
            }
        }
        t.nq = t.nx;
        if latent {
            for j in 0..l.na {
                t.idx[t.nx] = CHAIN_DIM + j;
                t.pos[CHAIN_DIM + j] = Some(t.nx);
                t.lower[t.nx] = 0.0;
                t.upper[t.nx] = 1.0;
                t.nx += 1;
            }
        }
        let nx = t.nx;
        // the rows and columns of the full space in use
        let nqa = 4 * l.n;
        let na = l.na;
        let (used, nu) = l.used();
        let used = &used[..nu];
        let slots = CHAIN_DIM..CHAIN_DIM + na;
        // the start (a full point) and the prior's covariance over the full
        // space
        let mut full = [0.0; NX];
        let cov = &mut ws.cov;
        for &f in used {
            cov[f][..nqa].fill(0.0);
            cov[f][slots.clone()].fill(0.0);
        }
        let mut start_evals = 0;
        let near;
        let walk = |slot: usize| {
            let w = s.pressure_walk / l.p_max[l.slot_segment[slot]];
            w * w
        };
        // (missed ticks widen the walks: their noise adds up)
        let ticks = 1.0 + f64::from(self.missed);
        match self.last {
            None => {
                // cold (issue 21): the model's equilibrium under the
                // measured pressures, or zero, with a wide prior about it
                if let Some(u) = &r.measured {
                    full[CHAIN_DIM..].copy_from_slice(u);
                }
                let (paths, evaluations) = self.equilibrium(&mut full);
                start_evals = evaluations;
                if let (true, Some(p)) = (latent, paths.as_ref()) {
                    self.lift_to_thresholds(&mut full, p);
                }
                near = paths;
                for f in 0..nqa {
                    let sd = s.cold_spread[f % 4];
                    cov[f][f] = sd * sd;
                }
                for j in 0..na {
                    cov[CHAIN_DIM + j][CHAIN_DIM + j] = 1.0;
                }
            }
            Some(last) => {
                full = last.x;
                near = Some(last.paths);
                let sens = &last.sensitivity;
                if let Some(u) = &r.measured {
                    // the start: the last estimate extrapolated along dQ/du
                    for f in 0..nqa {
                        let mut d = 0.0;
                        for j in 0..na {
                            d += sens[f][j] * (u[j] - last.x[CHAIN_DIM + j]);
                        }
                        full[f] += d;
                    }
                    full[CHAIN_DIM..].copy_from_slice(u);
                }
                // C = A Sigma A^T + W, A = [[I, -S], [0, I]] over (Q, u):
                // the error of z's reference point (e_(t-1) through T^-1,
                // u_(t-1)) is that of the last estimate, `dQ - S du`, `du`
                for &f in used {
                    cov[f][..nqa].copy_from_slice(&last.cov[f][..nqa]);
                    cov[f][slots.clone()].copy_from_slice(&last.cov[f][slots.clone()]);
                }
                if last.latent {
                    // A Sigma: rows of Q minus S times rows of u
                    for f in 0..nqa {
                        for &c in used {
                            let mut v = 0.0;
                            for j in 0..na {
                                v += sens[f][j] * last.cov[CHAIN_DIM + j][c];
                            }
                            cov[f][c] -= v;
                        }
                    }
                    // (A Sigma) A^T: columns of Q minus columns of u times S^T
                    for &rr in used {
                        let mut row = [0.0; CHAIN_DIM];
                        for f in 0..nqa {
                            let mut v = 0.0;
                            for j in 0..na {
                                v += cov[rr][CHAIN_DIM + j] * sens[f][j];
                            }
                            row[f] = v;
                        }
                        for f in 0..nqa {
                            cov[rr][f] -= row[f];
                        }
                    }
                }
                for f in 0..nqa {
                    let w = s.process_noise[f % 4];
                    cov[f][f] += w * w * ticks;
                }
                if latent {
                    for j in 0..na {
                        cov[CHAIN_DIM + j][CHAIN_DIM + j] += walk(j) * ticks;
                    }
                }
                t.warm = true;
            }
        }
        // pinned components at their pinned values
        for i in 0..l.n {
            let q = State::from_array([
                full[4 * i],
                full[4 * i + 1],
                full[4 * i + 2],
                full[4 * i + 3],
            ]);
            let q = self.chain.links()[i].segment.features().pin(q);
            full[4 * i..4 * i + 4].copy_from_slice(&q.to_array());
        }
        t.template = full;
        // the linear part's mean: a cold tick's start, a warm tick's last
        // pressures
        for k in 0..nx {
            t.mean[k] = match (self.last, t.idx[k] >= CHAIN_DIM) {
                (Some(last), true) => last.x[t.idx[k]],
                _ => full[t.idx[k]],
            };
        }
        // the whitening over z
        let c = &mut ws.gathered;
        for a in 0..nx {
            for b in 0..nx {
                c[a][b] = 0.5 * (cov[t.idx[a]][t.idx[b]] + cov[t.idx[b]][t.idx[a]]);
            }
        }
        if !cholesky(c, nx) {
            return (false, full, near, start_evals);
        }
        lower_inverse(c, nx, &mut ws.whiten);
        if let (true, Some(last)) = (t.warm, self.last) {
            // W P with P = diag(T^-1 over the state's unknowns, I): the
            // prior's rows are then W P de' with de' = (e - e_(t-1), u -
            // u_(t-1)) (module docs), T^-1 applied once per tick
            let (w, wp) = (&ws.whiten, &mut ws.jz);
            let nq = t.nq;
            for a in 0..nx {
                for b in 0..nx {
                    let mut v = 0.0;
                    if b < nq {
                        for cc in 0..nq.min(a + 1) {
                            v += w[a][cc] * last.t_inv[t.idx[cc]][t.idx[b]];
                        }
                    } else if b <= a {
                        v = w[a][b];
                    }
                    wp[a][b] = v;
                }
            }
            for a in 0..nx {
                ws.whiten[a][..nx].copy_from_slice(&ws.jz[a][..nx]);
            }
        }
        // the start: a latent pressure below its actuator's threshold at
        // the last estimate put on it
        let mut x0 = full;
        if let (true, Some(last)) = (latent, self.last) {
            self.lift_to_thresholds(&mut x0, &last.paths);
        }
        (true, x0, near, start_evals)
    }

    /// The full point of the unknowns `x`.
    pub(super) fn full(t: &Tick, x: &Vector) -> Vector {
        let mut f = t.template;
        for k in 0..t.nx {
            f[t.idx[k]] = x[k];
        }
        f
    }

    /// Evaluates the model at the unknowns `x` into `out` (with the
    /// Jacobian's pieces when `jacobian`); false where it cannot be.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn evaluate(
        &self,
        t: &Tick,
        whiten: &Square,
        r: &Readings,
        x: &Vector,
        jacobian: bool,
        near: Option<&[[PathState; MAX_PATHS]; MAX_SEGMENTS]>,
        out: &mut Eval,
    ) -> bool {
        let l = self.layout;
        let n = l.n;
        if !x[..t.nx].iter().all(|v| v.is_finite()) {
            return false;
        }
        let full = Self::full(t, x);
        let (states, p) = self.unpack(&full);
        if !states[..n].iter().all(|q| q.lambda > 0.0) {
            return false;
        }
        let rows: [&[f64]; MAX_SEGMENTS] = core::array::from_fn(|i| &p[i][..l.n_actuators[i]]);
        self.chain.evaluate_into(
            &states[..n],
            &rows[..n],
            &self.memory[..n],
            jacobian,
            near,
            &mut out.ev,
        );
        if !out.ev.splits_converged {
            return false;
        }
        out.x = *x;
        out.z = self.prior_z(t, &full, x, &out.ev);
        out.cost = self.cost(t, whiten, r, &full, &out.z, &out.ev);
        out.cost.is_finite()
    }

    /// The prior's residual before its whitening at a point, `de' = (e -
    /// e_(t-1), u - u_(t-1))` of a warm tick (its rows are `W T^-1 de'`,
    /// module docs), `x - mean` of a cold one.
    pub(super) fn prior_z(
        &self,
        t: &Tick,
        full: &Vector,
        x: &Vector,
        ev: &ChainEvaluation,
    ) -> Vector {
        let mut z = [0.0; NX];
        for k in 0..t.nx {
            z[k] = x[k] - t.mean[k];
        }
        if let (true, Some(m)) = (t.warm, self.last) {
            for k in 0..t.nq {
                let f = t.idx[k];
                z[k] = full[f] - ev.g[f] - m.model_error[f];
            }
        }
        z
    }

    /// The cost at a point: half the squares of the sensor rows, the model
    /// rows and the whitened prior.
    pub(super) fn cost(
        &self,
        t: &Tick,
        whiten: &Square,
        r: &Readings,
        full: &Vector,
        z: &Vector,
        ev: &ChainEvaluation,
    ) -> f64 {
        let l = self.layout;
        let s = self.settings;
        let inv_s = 1.0 / s.sensor_noise;
        let mut sum = 0.0;
        // the sensors, (l_meas - l_x) / sigma_s (seed 000 eq. 14; issue 21)
        for i in 0..l.n {
            for j in 0..l.n_sensors[i] {
                if r.valid[i][j] {
                    let lx = ev.paths[i][l.sensor_path[i][j]].component_length;
                    let v = (r.lengths[i][j] - lx) * inv_s;
                    sum += v * v;
                }
            }
        }
        // the model, (Q - G(Q, P)) / sigma_m (eq. 17, spec section 5;
        // issue 21)
        for f in 0..4 * l.n {
            if l.free[f] {
                let v = (full[f] - ev.g[f]) / s.model_noise[f % 4];
                sum += v * v;
            }
        }
        // the prior (issue 21): |W P de'|^2
        for a in 0..t.nx {
            let mut w = 0.0;
            for b in 0..t.nx {
                w += whiten[a][b] * z[b];
            }
            sum += w * w;
        }
        0.5 * sum
    }

    /// `de/dx` over the tick's unknowns at an evaluation with its Jacobian
    /// (rows: the free state components in the unknowns' order): `I -
    /// dG/dQ` and, for a segment's own latent pressures, `-dG/du = -s_k
    /// (dT_k/dP) P_max` (spec section 5, as [`Chain`]'s sensitivity).
    pub(super) fn de_dx(&self, t: &Tick, e: &Eval, out: &mut [[f64; NX]; CHAIN_DIM]) -> bool {
        let l = self.layout;
        let Some(dg) = e.ev.jacobian.as_ref() else {
            return false;
        };
        // (column-major)
        let dg = dg.as_slice();
        for k in 0..t.nq {
            let f = t.idx[k];
            let i = f / 4;
            let c = f % 4;
            let row = &mut out[k];
            row[..t.nx].fill(0.0);
            for k2 in 0..t.nq {
                let f2 = t.idx[k2];
                row[k2] = -dg[f2 * CHAIN_DIM + f];
            }
            row[k] += 1.0;
            let seg = &self.chain.links()[i].segment;
            for a in 0..l.n_actuators[i] {
                if let Some(u) = t.pos[CHAIN_DIM + l.slot_of[i][a]] {
                    let kp = l.actuator_path[i][a];
                    row[u] = -seg.cache(kp).per_tension[c] * e.ev.paths[i][kp].dt_dp * l.p_max[i];
                }
            }
        }
        true
    }

    /// The normal equations at evaluation `at` (with its Jacobian): `H =
    /// J^T J` and `g = J^T r` of all rows, over the unknowns, into `ws.h`;
    /// false without the Jacobian.
    pub(super) fn normal(
        &self,
        ws: &mut Workspace,
        r: &Readings,
        at: usize,
        g: &mut Vector,
    ) -> bool {
        let l = self.layout;
        let s = self.settings;
        let Workspace {
            evals,
            tick: t,
            whiten,
            h,
            de,
            ..
        } = ws;
        let e = &evals[at];
        let nx = t.nx;
        let nq = t.nq;
        for a in 0..nx {
            h[a][..nx].fill(0.0);
            g[a] = 0.0;
        }
        let inv_s = 1.0 / s.sensor_noise;
        // (the upper triangle is accumulated, then mirrored)
        // sensor rows: r = (l_meas - l_x) / sigma_s with dl_x/dq =
        // (dl_x/dl_k) dl_k/dq and dl_x/dP = -(dT_k/dP)/k_int at fixed l_k
        // (seed 000 eqs. 13-14, as estimate/tick.rs); columns increasing
        for i in 0..l.n {
            for j in 0..l.n_sensors[i] {
                if !r.valid[i][j] {
                    continue;
                }
                let k = l.sensor_path[i][j];
                let ps = &e.ev.paths[i][k];
                let res = (r.lengths[i][j] - ps.component_length) * inv_s;
                let mut cols = [0usize; 5];
                let mut vals = [0.0; 5];
                let mut nnz = 0;
                for c in 0..4 {
                    if let Some(a) = t.pos[4 * i + c] {
                        cols[nnz] = a;
                        vals[nnz] = -ps.dlx_dlk * e.ev.dl_dq[i][k][c] * inv_s;
                        nnz += 1;
                    }
                }
                if let Some((slot, ki)) = l.sensor_slot[i][j] {
                    if let Some(a) = t.pos[CHAIN_DIM + slot] {
                        cols[nnz] = a;
                        vals[nnz] = ps.dt_dp / ki * l.p_max[i] * inv_s;
                        nnz += 1;
                    }
                }
                for p in 0..nnz {
                    g[cols[p]] += vals[p] * res;
                    for q in p..nnz {
                        h[cols[p]][cols[q]] += vals[p] * vals[q];
                    }
                }
            }
        }
        if !self.de_dx(t, e, de) {
            return false;
        }
        let full = Self::full(t, &e.x);
        // model rows: r = e / sigma_m, dr/dx = (de/dx) / sigma_m
        for k in 0..nq {
            let f = t.idx[k];
            let w = 1.0 / s.model_noise[f % 4];
            let res = (full[f] - e.ev.g[f]) * w;
            let row = &de[k];
            for a in 0..nx {
                let va = row[a] * w * w;
                if va == 0.0 {
                    continue;
                }
                g[a] += row[a] * w * res;
                let ha = &mut h[a];
                for b in a..nx {
                    ha[b] += va * row[b];
                }
            }
        }
        // the prior: rows W P de' (the tick's whitening, [`Model::tick`]),
        // d de'/dx = de/dx for the state (warm) and the identity for the
        // rest
        let warm = t.warm && self.last.is_some();
        let q_rows = if warm { nq } else { 0 };
        for a in 0..nx {
            let wa = &whiten[a];
            let mut w = 0.0;
            let mut row = [0.0; NX];
            for b in 0..nx {
                let wab = wa[b];
                if wab == 0.0 {
                    continue;
                }
                w += wab * e.z[b];
                if b < q_rows {
                    for (rc, dc) in row[..nx].iter_mut().zip(de[b][..nx].iter()) {
                        *rc += wab * dc;
                    }
                } else {
                    row[b] += wab;
                }
            }
            for p in 0..nx {
                let rp = row[p];
                if rp == 0.0 {
                    continue;
                }
                g[p] += rp * w;
                let hp = &mut h[p];
                for q in p..nx {
                    hp[q] += rp * row[q];
                }
            }
        }
        for p in 0..nx {
            for q in 0..p {
                h[p][q] = h[q][p];
            }
        }
        true
    }

    /// The projected Gauss-Newton solve of a tick from the full point
    /// `x0_full` (the struct's docs); the final evaluation is
    /// `ws.evals[at]`, the normal matrix's factor there `ws.factor`.
    pub(super) fn solve(
        &self,
        ws: &mut Workspace,
        r: &Readings,
        x0_full: &Vector,
        near: Option<&[[PathState; MAX_PATHS]; MAX_SEGMENTS]>,
    ) -> Solved {
        let l = self.layout;
        let s = self.settings;
        let t = ws.tick;
        let nx = t.nx;
        let mut out = Solved {
            at: 0,
            status: ChainEstimateStatus::EvaluationFailed,
            iterations: 0,
            evaluations: 0,
            initial_cost: f64::NAN,
            predicted_decrease: f64::NAN,
        };
        let mut x = [0.0; NX];
        for k in 0..nx {
            x[k] = x0_full[t.idx[k]].clamp(t.lower[k], t.upper[k]);
        }
        let mut cur = 0;
        out.evaluations += 1;
        if !self.evaluate(&t, &ws.whiten, r, &x, true, near, &mut ws.evals[0]) {
            return out;
        }
        out.initial_cost = ws.evals[0].cost;
        let mut g = [0.0; NX];
        loop {
            if !self.normal(ws, r, cur, &mut g) {
                out.status = ChainEstimateStatus::EvaluationFailed;
                break;
            }
            // the full normal matrix's factor (the posterior's covariance)
            for a in 0..nx {
                ws.factor[a][..nx].copy_from_slice(&ws.h[a][..nx]);
            }
            if !cholesky(&mut ws.factor, nx) {
                out.status = ChainEstimateStatus::Singular;
                break;
            }
            // the active set: latent pressures on a bound of the box whose
            // descent direction points out of it are held there; a free one
            // whose step would leave the box is then held on the bound it
            // would cross, and an actuator's kink the step would cross is
            // held as a constraint ([`Model::kink`]); the step solved again
            // until it crosses neither
            let (lo, hi) = (&t.lower, &t.upper);
            let mut fixed: [Option<f64>; NX] = [None; NX];
            for k in 0..nx {
                if (x[k] <= lo[k] && g[k] > 0.0) || (x[k] >= hi[k] && g[k] < 0.0) {
                    fixed[k] = Some(0.0);
                }
            }
            // (every pressurised actuator's kink, its pressure latent or
            // measured: at a measured pressure the kink is in the state
            // alone, where the model rows' slope jumps as the actuator goes
            // slack, and a step across it stalled the line search)
            let mut slot_of_kink = [0usize; MAX_LATENT];
            let mut n_kinks = 0;
            for slot in 0..l.na {
                if let Some(kink) = self.kink(&t, &ws.evals[cur], slot) {
                    ws.kinks[n_kinks] = kink;
                    slot_of_kink[n_kinks] = slot;
                    n_kinks += 1;
                }
            }
            let mut active = [false; MAX_LATENT];
            let mut released = [false; MAX_LATENT];
            let mut step = [0.0; NX];
            let mut ok = false;
            for _ in 0..=nx + 2 * n_kinks {
                if !constrained_step(ws, &g, &fixed, nx, &active[..n_kinks], &mut step) {
                    // (a kink the free unknowns cannot follow: its
                    // pressure held instead where it is latent, else the
                    // kink let go)
                    let Some(q) = (0..n_kinks).rev().find(|q| active[*q]) else {
                        break;
                    };
                    active[q] = false;
                    match t.pos[CHAIN_DIM + slot_of_kink[q]] {
                        Some(k) => fixed[k] = Some(0.0),
                        None => released[q] = true,
                    }
                    continue;
                }
                let mut more = false;
                for k in 0..nx {
                    if fixed[k].is_none() && x[k] + step[k] < lo[k] {
                        fixed[k] = Some(lo[k] - x[k]);
                        more = true;
                    } else if fixed[k].is_none() && x[k] + step[k] > hi[k] {
                        fixed[k] = Some(hi[k] - x[k]);
                        more = true;
                    }
                }
                for q in 0..n_kinks {
                    let kink = &ws.kinks[q];
                    let mut gh = 0.0;
                    for k in 0..nx {
                        gh += kink.grad[k] * step[k];
                    }
                    let after = kink.c + gh;
                    if !active[q]
                        && !released[q]
                        && ((kink.taut && after < 0.0) || (!kink.taut && after > 0.0))
                    {
                        active[q] = true;
                        more = true;
                    }
                }
                if !more {
                    ok = true;
                    break;
                }
            }
            if !ok {
                out.status = ChainEstimateStatus::Singular;
                break;
            }
            // the quadratic model's decrease along the step
            let mut gh = 0.0;
            let mut hh = 0.0;
            for a in 0..nx {
                gh += g[a] * step[a];
                let mut v = 0.0;
                for b in 0..nx {
                    v += ws.h[a][b] * step[b];
                }
                hh += step[a] * v;
            }
            let decrease = -(gh + 0.5 * hh);
            out.predicted_decrease = decrease;
            if !decrease.is_finite() {
                out.status = ChainEstimateStatus::Singular;
                break;
            }
            if decrease <= s.tolerance {
                out.status = ChainEstimateStatus::Converged;
                break;
            }
            if out.iterations >= s.max_iterations {
                out.status = ChainEstimateStatus::MaxIterations;
                break;
            }
            out.iterations += 1;
            // each segment's state step bounded as the mechanics solve's
            let mut full_step = [0.0; NX];
            for k in 0..nx {
                full_step[t.idx[k]] = step[k];
            }
            let mut scale: f64 = 1.0;
            for i in 0..l.n {
                let dq = Vector4::new(
                    full_step[4 * i],
                    full_step[4 * i + 1],
                    full_step[4 * i + 2],
                    full_step[4 * i + 3],
                );
                let len = self.chain.links()[i].segment.body().length;
                let (_, sc) = mechanics::bounded(dq, &s.mechanics, len);
                scale = scale.min(sc);
            }
            let cost0 = ws.evals[cur].cost;
            let mut accepted = false;
            let mut tt = scale;
            for _ in 0..30 {
                let mut trial = x;
                for k in 0..nx {
                    trial[k] = (x[k] + tt * step[k]).clamp(t.lower[k], t.upper[k]);
                }
                let mut slope = 0.0;
                for k in 0..nx {
                    slope += g[k] * (trial[k] - x[k]);
                }
                let [a, b] = &mut ws.evals;
                let (now, next) = if cur == 0 { (&*a, b) } else { (&*b, a) };
                out.evaluations += 1;
                if self.evaluate(&t, &ws.whiten, r, &trial, true, Some(&now.ev.paths), next)
                    && next.cost <= cost0 + 1e-4 * slope
                {
                    accepted = true;
                    x = trial;
                    cur = 1 - cur;
                    break;
                }
                tt *= 0.5;
            }
            if !accepted {
                out.status = ChainEstimateStatus::NoProgress;
                break;
            }
        }
        out.at = cur;
        ws.grad = g;
        out
    }

    /// The kink of actuator `slot` (the chain's actuator index, its
    /// pressure measured or latent): the slack/taut edge of the actuator, seed 000 eq. 10's polynomial `c = F(P, l_x) = 0` (N;
    /// `c > 0` taut), and its gradient over the unknowns, `dc/dx = dF/dl_x
    /// dl_x/dx + (c1 + c3 l_x) dP/du` (the last term only where the
    /// pressure is an unknown; as estimate/tick.rs's kinks), at the
    /// evaluation, and which side the evaluation's derivatives are of
    /// (taut: the actuator pulls; near the kink this, not the sign of `c`,
    /// says which side the interface split took). `None` without a
    /// pressurised actuator. Across a kink the cost's slope jumps (slack,
    /// the pressure has no gradient, and the model rows' `G(Q, P)` loses
    /// the actuator's pull), so a step that would cross one from
    /// the side of its derivatives stops on it (the constraint `c + dc/dx
    /// h = 0`): on a kink the cost is smooth along it, and the step
    /// constrained to it is the same from either side.
    pub(super) fn kink(&self, t: &Tick, e: &Eval, slot: usize) -> Option<Kink> {
        let l = self.layout;
        let (i, a) = (l.slot_segment[slot], l.slot_actuator[slot]);
        let seg = &self.chain.links()[i].segment;
        let kp = l.actuator_path[i][a];
        let ps = &e.ev.paths[i][kp];
        let act = seg.path(kp).and_then(|p| p.actuator)?;
        let c = ps.force_polynomial;
        if !(ps.pressure > 0.0 && c.is_finite()) {
            return None;
        }
        let [_, c1, _, c3, _] = act.coefficients;
        let slope = ps.force_polynomial_slope;
        let dlx_dp = match (
            seg.features().interface,
            seg.path(kp).and_then(|p| p.interface_stiffness),
        ) {
            (true, Some(ki)) if ki > 0.0 => -ps.dt_dp / ki,
            _ => 0.0,
        };
        let mut grad = [0.0; NX];
        for comp in 0..4 {
            if let Some(u) = t.pos[4 * i + comp] {
                grad[u] = slope * ps.dlx_dlk * e.ev.dl_dq[i][kp][comp];
            }
        }
        if let Some(k) = t.pos[CHAIN_DIM + slot] {
            grad[k] = (c1 + c3 * ps.component_length + slope * dlx_dp) * l.p_max[i];
        }
        grad.iter().all(|v| v.is_finite()).then_some(Kink {
            c,
            grad,
            taut: ps.actuator_tension > 0.0,
        })
    }

    /// The estimate of a converged solve (final evaluation `at`, the
    /// normal matrix's factor `ws.factor`), and the next tick's prior
    /// written into `last`.
    pub(super) fn posterior(
        &self,
        ws: &mut Workspace,
        r: &Readings,
        at: usize,
        report: ChainEstimateReport,
        last: &mut Last,
    ) -> ChainEstimate {
        let l = self.layout;
        let n = l.n;
        let t = &ws.tick;
        let nx = t.nx;
        let e = &ws.evals[at];
        let full = Self::full(t, &e.x);
        let (states, pressures) = self.unpack(&full);
        if !self.linearisation(e, &mut last.t_inv, &mut last.sensitivity) {
            // (singular: the state then does not follow the pressures in
            // the next prior)
            last.t_inv = [[0.0; CHAIN_DIM]; CHAIN_DIM];
            for f in 0..CHAIN_DIM {
                last.t_inv[f][f] = 1.0;
            }
            last.sensitivity = [[0.0; MAX_LATENT]; CHAIN_DIM];
        }
        // the posterior covariance over the unknowns (the normal matrix's
        // inverse, L^-T L^-1), into the full space: the rows and columns
        // in use cleared, the unknowns' block written
        lower_inverse(&ws.factor, nx, &mut ws.reduced);
        let li = &ws.reduced;
        let nqa = 4 * n;
        let (used, nu) = l.used();
        for &f in &used[..nu] {
            last.cov[f][..nqa].fill(0.0);
            last.cov[f][CHAIN_DIM..CHAIN_DIM + l.na].fill(0.0);
        }
        for a in 0..nx {
            for b in 0..=a {
                let mut v = 0.0;
                for k in a..nx {
                    v += li[k][a] * li[k][b];
                }
                last.cov[t.idx[a]][t.idx[b]] = v;
                last.cov[t.idx[b]][t.idx[a]] = v;
            }
        }
        let cov = &last.cov;
        let mut covariance = SMatrix::<f64, CHAIN_DIM, CHAIN_DIM>::zeros();
        for a in 0..nqa {
            for b in 0..nqa {
                covariance[(a, b)] = cov[a][b];
            }
        }
        let mut pressure_std = [[0.0; MAX_PATHS]; MAX_SEGMENTS];
        for i in 0..n {
            let seg = &self.chain.links()[i].segment;
            for a in 0..l.n_actuators[i] {
                let s = CHAIN_DIM + l.slot_of[i][a];
                let mut sd = crate::math::sqrt(cov[s][s].max(0.0)) * l.p_max[i];
                // A latent pressure at or under its actuator's threshold
                // (slack: the solve holds it on the kink) reads the same
                // anywhere in [0, threshold]; the normal matrix sees only
                // the taut side. Its spread is at least the RMS distance
                // of that interval from its top, threshold / sqrt(3).
                if r.measured.is_none() {
                    if let Some(t) = threshold_pressure(seg, a, &e.ev.paths[i]) {
                        if pressures[i][a] <= t * (1.0 + 1e-3) {
                            sd = sd.max(t / crate::math::sqrt(3.0));
                        }
                    }
                }
                pressure_std[i][a] = sd;
            }
        }
        let mut residuals = [[f64::NAN; MAX_PATHS]; MAX_SEGMENTS];
        let (mut sensor_chi2, mut sensor_rows) = (0.0, 0);
        let inv_s = 1.0 / self.settings.sensor_noise;
        for i in 0..n {
            for j in 0..l.n_sensors[i] {
                if r.valid[i][j] {
                    let d = r.lengths[i][j] - e.ev.paths[i][l.sensor_path[i][j]].component_length;
                    residuals[i][j] = d;
                    sensor_chi2 += d * inv_s * d * inv_s;
                    sensor_rows += 1;
                }
            }
        }
        let mut model_error = [[0.0; 4]; MAX_SEGMENTS];
        let mut error = [0.0; CHAIN_DIM];
        for f in 0..nqa {
            if l.free[f] {
                error[f] = full[f] - e.ev.g[f];
                model_error[f / 4][f % 4] = error[f];
            }
        }
        last.x = full;
        last.latent = r.measured.is_none();
        last.model_error = error;
        last.paths = e.ev.paths;
        ChainEstimate {
            states,
            n,
            covariance,
            pressures,
            pressure_std,
            residuals,
            sensor_chi2,
            sensor_rows,
            model_error,
            memory: *self.memory,
            report,
            exact_model_probability: 0.0,
            exact_model_misfit: f64::NAN,
            status: [[crate::estimate::SensorStatus::Used; MAX_PATHS]; MAX_SEGMENTS],
        }
    }

    /// `T^-1 = (I - dG/dQ)^-1` and `dQ/du = T^-1 dG/du` at an evaluation
    /// with its Jacobian (the implicit function theorem on `Q = G(Q, P)`,
    /// spec section 5, as [`crate::chain::ChainEquilibrium::sensitivity`];
    /// per unit of scaled pressure). A pinned component's rows and columns
    /// are the identity's (it does not move).
    pub(super) fn linearisation(
        &self,
        e: &Eval,
        t_inv: &mut Stacked,
        sens: &mut [[f64; MAX_LATENT]; CHAIN_DIM],
    ) -> bool {
        let l = self.layout;
        let m = 4 * l.n;
        let Some(dg) = e.ev.jacobian.as_ref() else {
            return false;
        };
        let dg = dg.as_slice();
        let mut a: Stacked = [[0.0; CHAIN_DIM]; CHAIN_DIM];
        *t_inv = [[0.0; CHAIN_DIM]; CHAIN_DIM];
        for f in 0..CHAIN_DIM {
            t_inv[f][f] = 1.0;
            if f >= m || !l.free[f] {
                a[f][f] = 1.0;
                continue;
            }
            for f2 in 0..m {
                if l.free[f2] {
                    a[f][f2] = -dg[f2 * CHAIN_DIM + f];
                }
            }
            a[f][f] += 1.0;
        }
        if !lu_solve(&mut a, m, t_inv, m) {
            return false;
        }
        *sens = [[0.0; MAX_LATENT]; CHAIN_DIM];
        for i in 0..l.n {
            let seg = &self.chain.links()[i].segment;
            for act in 0..l.n_actuators[i] {
                let k = l.actuator_path[i][act];
                let per = seg.cache(k).per_tension;
                let slot = l.slot_of[i][act];
                let dt = e.ev.paths[i][k].dt_dp * l.p_max[i];
                for f in 0..m {
                    let mut v = 0.0;
                    for c in 0..4 {
                        if l.free[4 * i + c] {
                            v += t_inv[f][4 * i + c] * per[c];
                        }
                    }
                    sens[f][slot] = v * dt;
                }
            }
        }
        sens.iter().all(|row| row.iter().all(|v| v.is_finite()))
    }
}
