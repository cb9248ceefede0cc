//! Spencer, Dyke, Sain and Carlson (1997), "Phenomenological model for magnetorheological
//! dampers", J. Eng. Mech. 123(3), 230-238: the modified Bouc-Wen model with the parameters the
//! paper publishes for its damper, simulated here from the paper's own equations (its own
//! variables: an evolutionary variable z with the unit of length, β and γ in 1/length², a
//! first-order command filter), independently of any mrlab model code, and driven like the
//! paper's identification tests: a band-limited random displacement and a voltage switching
//! between 0 and 2.25 V. A reference problem with known answers for damper identification.
//!
//! The equations (paper eqs. 6-9):
//!
//! ```text
//! F  = c1 ẏ + k1 (x − x0)
//! ż  = −γ |ẋ − ẏ| z |z|^(n−1) − β (ẋ − ẏ) |z|^n + A (ẋ − ẏ)
//! ẏ  = [α z + c0 ẋ + k0 (x − y)] / (c0 + c1)
//! α  = αa + αb u,  c1 = c1a + c1b u,  c0 = c0a + c0b u,  u̇ = −η (u − v)
//! ```

/// The paper's parameters (converted to SI: N·s/cm × 100 = N·s/m, N/cm × 100 = N/m,
/// cm⁻² × 10⁴ = m⁻²).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spencer1997 {
    /// c0a [N·s/m] (21.0 N·s/cm).
    pub c0a_n_s_m: f64,
    /// c0b [N·s/(m·V)] (3.50 N·s/(cm·V)).
    pub c0b_n_s_m_v: f64,
    /// k0 [N/m] (46.9 N/cm).
    pub k0_n_m: f64,
    /// c1a [N·s/m] (283 N·s/cm).
    pub c1a_n_s_m: f64,
    /// c1b [N·s/(m·V)] (2.95 N·s/(cm·V)).
    pub c1b_n_s_m_v: f64,
    /// k1 [N/m] (5.00 N/cm).
    pub k1_n_m: f64,
    /// x0 [m] (14.3 cm).
    pub x0_m: f64,
    /// αa [N/m] (140 N/cm; z has the unit of length).
    pub alpha_a_n_m: f64,
    /// αb [N/(m·V)] (695 N/(cm·V)).
    pub alpha_b_n_m_v: f64,
    /// γ [1/m²] (363 cm⁻²).
    pub gamma_1_m2: f64,
    /// β [1/m²] (363 cm⁻²).
    pub beta_1_m2: f64,
    /// A [-] (301).
    pub a: f64,
    /// n [-] (2).
    pub n: f64,
    /// η [1/s] (190).
    pub eta_1_s: f64,
}

/// The same model in a normalised Bouc-Wen form, ż = A (w) − β' w |z|^n − γ' |w| z |z|^(n−1)
/// with β' + γ' = A' (so |z| ≤ 1 and α carries the force unit), as mrlab writes it:
/// z = z_paper / Z with Z = (A / (β + γ))^(1/n), α' = α Z, A' = A / Z [1/m],
/// r = (γ − β) / (γ + β), and the offset f0 = −k1 x0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Normalised {
    /// α' at 0 V [N].
    pub alpha_a_n: f64,
    /// dα'/du [N/V].
    pub alpha_b_n_v: f64,
    /// A' [1/m].
    pub a_1_m: f64,
    /// r [-].
    pub r: f64,
    /// Force offset f0 = −k1 x0 [N].
    pub f0_n: f64,
    /// Z [m].
    pub z_scale_m: f64,
}

impl Spencer1997 {
    /// The parameters of the paper's Table 1 (its damper, identified on its own tests).
    pub fn published() -> Self {
        Self {
            c0a_n_s_m: 21.0e2,
            c0b_n_s_m_v: 3.50e2,
            k0_n_m: 46.9e2,
            c1a_n_s_m: 283.0e2,
            c1b_n_s_m_v: 2.95e2,
            k1_n_m: 5.00e2,
            x0_m: 14.3e-2,
            alpha_a_n_m: 140.0e2,
            alpha_b_n_m_v: 695.0e2,
            gamma_1_m2: 363.0e4,
            beta_1_m2: 363.0e4,
            a: 301.0,
            n: 2.0,
            eta_1_s: 190.0,
        }
    }

    /// The normalised form (see [`Normalised`]).
    pub fn normalised(&self) -> Normalised {
        let z = (self.a / (self.beta_1_m2 + self.gamma_1_m2)).powf(1.0 / self.n);
        Normalised {
            alpha_a_n: self.alpha_a_n_m * z,
            alpha_b_n_v: self.alpha_b_n_m_v * z,
            a_1_m: self.a / z,
            r: (self.gamma_1_m2 - self.beta_1_m2) / (self.gamma_1_m2 + self.beta_1_m2),
            f0_n: -self.k1_n_m * self.x0_m,
            z_scale_m: z,
        }
    }

    /// The parameters in the normalised form as the slots of a command-dependent model with
    /// linear laws, in SI, under the names mrlab's damper models give them: `alpha`, `alpha·u`,
    /// `c0`, `c0·u`, `c1`, `c1·u`, `k0`, `k1`, `A`, `r`, `n`, `f0`.
    pub fn normalised_slots(&self) -> Vec<(&'static str, f64)> {
        let z = self.normalised();
        vec![
            ("alpha", z.alpha_a_n),
            ("alpha·u", z.alpha_b_n_v),
            ("c0", self.c0a_n_s_m),
            ("c0·u", self.c0b_n_s_m_v),
            ("c1", self.c1a_n_s_m),
            ("c1·u", self.c1b_n_s_m_v),
            ("k0", self.k0_n_m),
            ("k1", self.k1_n_m),
            ("A", z.a_1_m),
            ("r", z.r),
            ("n", self.n),
            ("f0", z.f0_n),
        ]
    }

    /// State derivatives (z, y, u) at displacement `x`, velocity `v`, command `cmd`.
    fn rates(&self, st: [f64; 3], x: f64, v: f64, cmd: f64) -> ([f64; 3], f64) {
        let [z, y, u] = st;
        let alpha = self.alpha_a_n_m + self.alpha_b_n_m_v * u;
        let c0 = self.c0a_n_s_m + self.c0b_n_s_m_v * u;
        let c1 = self.c1a_n_s_m + self.c1b_n_s_m_v * u;
        let yd = (alpha * z + c0 * v + self.k0_n_m * (x - y)) / (c0 + c1);
        let w = v - yd;
        let az = z.abs();
        let zn1 = az.powf(self.n - 1.0);
        let zd = -self.gamma_1_m2 * w.abs() * z * zn1 - self.beta_1_m2 * w * az * zn1 + self.a * w;
        let ud = -self.eta_1_s * (u - cmd);
        ([zd, yd, ud], c1 * yd + self.k1_n_m * (x - self.x0_m))
    }

    /// The force of the paper's model over an excitation, from rest (z = 0, y = x(0), the
    /// filtered command settled at its first value): classical RK4 on `substeps` steps per
    /// sample, the displacement and velocity evaluated exactly between samples, the command
    /// held over each sample interval.
    pub fn force(&self, e: &Excitation, substeps: usize) -> Vec<f64> {
        let m = substeps.max(1);
        let h = e.dt_s / m as f64;
        let mut st = [0.0, e.displacement_m(0.0), e.command_v.first().copied().unwrap_or(0.0)];
        let mut out = Vec::with_capacity(e.len());
        for i in 0..e.len() {
            let t0 = i as f64 * e.dt_s;
            out.push(self.rates(st, e.displacement_m(t0), e.velocity_m_s(t0), e.command_v[i]).1);
            let cmd = e.command_v[i];
            for k in 0..m {
                let t = t0 + k as f64 * h;
                let f = |s: [f64; 3], t: f64| self.rates(s, e.displacement_m(t), e.velocity_m_s(t), cmd).0;
                let add = |s: [f64; 3], d: [f64; 3], c: f64| [s[0] + c * d[0], s[1] + c * d[1], s[2] + c * d[2]];
                let k1 = f(st, t);
                let k2 = f(add(st, k1, 0.5 * h), t + 0.5 * h);
                let k3 = f(add(st, k2, 0.5 * h), t + 0.5 * h);
                let k4 = f(add(st, k3, h), t + h);
                for j in 0..3 {
                    st[j] += h / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
                }
            }
        }
        out
    }
}

/// A deterministic excitation: displacement as a sum of sinusoids (exact at any time), a
/// switching command sampled at the record's rate.
#[derive(Debug, Clone, PartialEq)]
pub struct Excitation {
    /// Sample interval [s].
    pub dt_s: f64,
    /// (frequency [Hz], amplitude [m], phase [rad]) of each component.
    pub components: Vec<(f64, f64, f64)>,
    /// The command per sample [V].
    pub command_v: Vec<f64>,
}

/// SplitMix64 (Steele, Lea & Flood 2014): a tiny seeded generator, so that the reference
/// problem does not depend on any RNG crate's stream.
/// A record of the paper's damper as a rig would give it: the excitation's displacement and
/// velocity at the samples, its command, and the model's force with measurement noise.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Sample interval [s].
    pub dt_s: f64,
    /// Displacement [m].
    pub x_m: Vec<f64>,
    /// Velocity [m/s].
    pub v_m_s: Vec<f64>,
    /// Command [V].
    pub command_v: Vec<f64>,
    /// Force with noise [N].
    pub f_n: Vec<f64>,
}

impl Spencer1997 {
    /// The damper under `e` ([`Spencer1997::force`], 20 sub-steps) with force noise of
    /// `noise_n` rms: each sample adds a sum of 12 uniforms from a linear congruential
    /// generator seeded with `seed` (approximately Gaussian, deterministic).
    pub fn record(&self, e: &Excitation, noise_n: f64, seed: u64) -> Record {
        let mut f = self.force(e, 20);
        let mut state = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
        let mut uniform = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for v in &mut f {
            *v += noise_n * ((0..12).map(|_| uniform()).sum::<f64>() - 6.0);
        }
        let t: Vec<f64> = (0..e.len()).map(|i| i as f64 * e.dt_s).collect();
        Record {
            dt_s: e.dt_s,
            x_m: t.iter().map(|&t| e.displacement_m(t)).collect(),
            v_m_s: t.iter().map(|&t| e.velocity_m_s(t)).collect(),
            command_v: e.command_v.clone(),
            f_n: f,
        }
    }
}

struct SplitMix(u64);

impl SplitMix {
    fn next_f64(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }
}

impl Excitation {
    /// A band-limited random displacement: 200 components at random frequencies in
    /// 0.5-`f_max_hz`, amplitudes ∝ 1/f (a flat velocity spectrum, as a servo-hydraulic rig's
    /// random test), random phases, scaled to a peak of `peak_m`; and a command that switches
    /// between 0 and `high_v` after holds of 0.05-0.5 s (uniform). `seed` picks both.
    pub fn random(fs_hz: f64, duration_s: f64, f_max_hz: f64, peak_m: f64, high_v: f64, seed: u64) -> Self {
        let mut rng = SplitMix(seed);
        let dt = 1.0 / fs_hz;
        let n = (duration_s * fs_hz).round() as usize + 1;
        let mut components: Vec<(f64, f64, f64)> = (0..200)
            .map(|_| {
                let f = 0.5 + (f_max_hz - 0.5) * rng.next_f64();
                (f, 1.0 / f, 2.0 * std::f64::consts::PI * rng.next_f64())
            })
            .collect();
        let mut e = Self { dt_s: dt, components: components.clone(), command_v: Vec::new() };
        let peak = (0..n).map(|i| e.displacement_m(i as f64 * dt).abs()).fold(0.0f64, f64::max);
        for c in &mut components {
            c.1 *= peak_m / peak;
        }
        e.components = components;
        let mut command = Vec::with_capacity(n);
        let mut level = if rng.next_f64() < 0.5 { 0.0 } else { high_v };
        while command.len() < n {
            let hold = ((0.05 + 0.45 * rng.next_f64()) * fs_hz).round() as usize;
            command.extend(std::iter::repeat_n(level, hold.max(1)));
            level = if level == 0.0 { high_v } else { 0.0 };
        }
        command.truncate(n);
        e.command_v = command;
        e
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.command_v.len()
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.command_v.is_empty()
    }

    /// Displacement at time `t` [m].
    pub fn displacement_m(&self, t: f64) -> f64 {
        self.components.iter().map(|(f, a, p)| a * (2.0 * std::f64::consts::PI * f * t + p).sin()).sum()
    }

    /// Velocity at time `t` [m/s].
    pub fn velocity_m_s(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|(f, a, p)| a * 2.0 * std::f64::consts::PI * f * (2.0 * std::f64::consts::PI * f * t + p).cos())
            .sum()
    }

    /// Acceleration at time `t` [m/s²].
    pub fn acceleration_m_s2(&self, t: f64) -> f64 {
        self.components
            .iter()
            .map(|(f, a, p)| {
                -a * (2.0 * std::f64::consts::PI * f).powi(2) * (2.0 * std::f64::consts::PI * f * t + p).sin()
            })
            .sum()
    }
}
