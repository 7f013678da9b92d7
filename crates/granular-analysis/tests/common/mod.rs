//! A synthetic run directory whose tables obey the paper's scaling forms with known
//! exponents (deliberately *not* the paper's values), with multiplicative noise of
//! the size the stated standard errors say.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::Path;

use granular_ensemble::config::Config;
use granular_ensemble::rundir::{self, CaseEntry, Manifest, Status};
use granular_ensemble::study::{ProgramInfo, Study};
use granular_observe::table::Table;
use granular_observe::table_id::TableId;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// See [`Truth::z`].
pub const Z0: f64 = 0.2;

/// The exponents and sizes of a synthetic study.
#[derive(Debug, Clone)]
pub struct Truth {
    pub x1: f64,
    pub x2: f64,
    pub eta: f64,
    pub tau: f64,
    pub deltas: Vec<f64>,
    pub k_max: i32,
    pub m_max: usize,
    /// Boxes times realizations: turns N(m,t) into cluster counts.
    pub samples: f64,
    /// Extra relative noise floor.
    pub floor: f64,
    /// Whether the early transient is modelled: before clusters are compact their
    /// internal velocity spread follows the gas temperature (`sigma ~ 2 T`), not the
    /// scaling form, and the size distribution is that of random box occupation.
    pub transient: bool,
}

impl Default for Truth {
    fn default() -> Self {
        Truth {
            x1: 2.7,
            x2: 2.4,
            eta: 0.8,
            tau: 1.6,
            deltas: vec![0.001, 0.002, 0.004, 0.008],
            k_max: 14,
            m_max: 600,
            samples: 2.0e7,
            floor: 0.02,
            transient: true,
        }
    }
}

impl Truth {
    pub fn c(&self) -> f64 {
        self.x2 / self.x1
    }

    /// The scaling variable of sigma and W_f, `z = t delta^(2/x1) m^(-x2/x1) / Z0`
    /// (`Z0` sets the amplitude of sigma to that of the real gas: sigma(19, 16) ~ 0.02).
    pub fn z(&self, m: f64, t: f64, delta: f64) -> f64 {
        t * delta.powf(2.0 / self.x1) * m.powf(-self.c()) / Z0
    }

    /// sigma = delta^2 g(z), g = z^-x1 + 1/2; with the transient, combined as
    /// `(s^-4 + gas^-4)^(-1/4)` with the gas scale `4 E(t) w(t)`,
    /// `w = 0.1 + 0.9 / (1 + (t/8)^4)`: early on clusters are not compact and sigma
    /// follows the gas; whichever is smaller dominates, with a sharp crossover.
    pub fn sigma(&self, m: f64, t: f64, delta: f64) -> f64 {
        if m < 2.0 {
            return 0.0;
        }
        let s = self.sigma_scaling(m, t, delta);
        if self.transient {
            let gas = 4.0 * self.energy(t) * (0.1 + 0.9 / (1.0 + (t / 8.0).powi(4)));
            (s.powi(-4) + gas.powi(-4)).powf(-0.25)
        } else {
            s
        }
    }

    /// The scaling form of sigma alone.
    pub fn sigma_scaling(&self, m: f64, t: f64, delta: f64) -> f64 {
        delta * delta * (self.z(m, t, delta).powf(-self.x1) + 0.5)
    }

    /// The crossover size scale, `m* ~ delta^(2/x2) t^(x1/x2)` (where `z = 1`).
    pub fn m_star(&self, t: f64, delta: f64) -> f64 {
        (t * delta.powf(2.0 / self.x1) / Z0).powf(1.0 / self.c())
    }

    /// N = t^(-4/3) f3(m/t^(2/3)) (1 + y^-(4 (tau - 1/2)))^(1/4),
    /// y = m / m*(t, delta); with the transient, before t ~ 4 the
    /// distribution relaxes from the random-occupation one, 0.1 e^(-m/3).
    pub fn n(&self, m: f64, t: f64, delta: f64) -> f64 {
        let z = m / t.powf(2.0 / 3.0);
        let f3 = (2.0 * std::f64::consts::PI * z).powf(-0.5) * (-(z / 3.0).powi(4)).exp();
        let y = m / self.m_star(t, delta);
        let n = t.powf(-4.0 / 3.0) * f3 * (1.0 + y.powf(-4.0 * (self.tau - 0.5))).powf(0.25);
        if self.transient {
            let w = 1.0 / (1.0 + (t / 4.0).powi(6));
            (1.0 - w) * n + w * 0.1 * (-m / 3.0).exp()
        } else {
            n
        }
    }

    /// W_f = m^eta h(z), h(u) = 0.02 u^2 / (1 + u^2).
    pub fn wf(&self, m: f64, t: f64, delta: f64) -> f64 {
        let u = self.z(m, t, delta);
        m.powf(self.eta) * 0.02 * u * u / (1.0 + u * u) / 100.0
    }

    pub fn uc2(&self, t: f64) -> f64 {
        0.4 * t.powf(-2.0 / 3.0)
    }

    pub fn energy(&self, t: f64) -> f64 {
        0.2214 * t.powf(-2.0 / 3.0) + 0.3 / (1.0 + t).powi(2)
    }

    pub fn m_max_of(&self, t: f64) -> f64 {
        2.0 * t.powf(2.0 / 3.0) + 1.0
    }
}

fn case_name(delta: f64) -> String {
    format!("delta_{delta}")
}

/// The typed manifest of a synthetic step-law study with these deltas, observed at
/// `t = 1, 2, 4, ..., 2^k_max` (and `t + 1`), every case complete with `realizations`.
pub fn manifest(deltas: &[f64], k_max: i32, realizations: u64) -> Manifest {
    manifest_with(deltas, k_max, realizations, "")
}

/// [`manifest`] with `extra` appended to the configuration (after `[observe]`: its
/// keys or later tables, `[observe.variants]` say).
pub fn manifest_with(deltas: &[f64], k_max: i32, realizations: u64, extra: &str) -> Manifest {
    let list: Vec<String> = deltas.iter().map(|d| format!("{d}")).collect();
    let text = format!(
        "version = 1\nname = \"synthetic\"\n[system]\nn = 20000\n[dynamics]\nlaw = \"step\"\n\
         r0 = 0.1\ndelta = [{}]\n[ensemble]\nrealizations = {realizations}\nseed = 1\n\
         [observe]\ntimes = {{ kind = \"powers_of_two\", t_max = {} }}\ndt = 1.0\n{extra}",
        list.join(", "),
        2f64.powi(k_max)
    );
    let program = ProgramInfo {
        name: "granular".into(),
        version: "synthetic".into(),
        git_revision: "unknown".into(),
        build: "synthetic".into(),
        toolchain: String::new(),
    };
    let config = Config::from_toml(&text, "synthetic").unwrap();
    let study = Study::new(&config, program).unwrap();
    let mut m = rundir::manifest(
        &study,
        &[],
        Status::Complete,
        0..realizations,
        None,
        Vec::new(),
    );
    m.cases = study
        .cases
        .iter()
        .map(|c| CaseEntry {
            name: c.name.clone(),
            law: c.law,
            state: format!("state/{}.acc", c.name),
            tables: format!("tables/{}", c.name),
            realizations_done: realizations,
            collisions_per_realization: 0.0,
            particles: c.particles,
            boxes: study.boxes as u64,
        })
        .collect();
    m
}

/// Writes `DIR/manifest.json` (the typed manifest of the study, no accumulator
/// states) and `DIR/tables/<case>/*.csv`. `rel` scales the noise (1 = the stated
/// standard errors); `seed` makes it reproducible.
pub fn write_study(dir: &Path, truth: &Truth, seed: u64, rel: f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut noise = move |sd: f64| -> f64 {
        let g: f64 = StandardNormal.sample(&mut rng);
        (g * sd * rel).exp()
    };
    let manifest = manifest(&truth.deltas, truth.k_max, 1000);
    std::fs::create_dir_all(dir).unwrap();
    let text = serde_json::to_string_pretty(&manifest).unwrap();
    std::fs::write(dir.join("manifest.json"), text).unwrap();
    let times: Vec<f64> = (0..=truth.k_max).map(|k| 2f64.powi(k)).collect();
    for &delta in &truth.deltas {
        let cdir = dir.join("tables").join(case_name(delta));
        std::fs::create_dir_all(&cdir).unwrap();
        let ts = ["t", "mean", "stderr", "count"];
        let sz = ["t", "m", "mean", "stderr", "count"];
        let bn = ["t", "m_lo", "m_hi", "m_mean", "mean", "stderr", "count"];
        let (mut energy, mut mmax, mut smax) = (Table::new(&ts), Table::new(&ts), Table::new(&ts));
        let (mut number, mut sigma, mut uc2, mut frag) = (
            Table::new(&sz),
            Table::new(&sz),
            Table::new(&sz),
            Table::new(&sz),
        );
        let (mut number_b, mut sigma_b, mut uc2_b) =
            (Table::new(&bn), Table::new(&bn), Table::new(&bn));
        let realizations = 1000.0;
        for &t in &times {
            let sd = 0.01;
            let e = truth.energy(t);
            energy.push(vec![t, e * noise(sd), e * sd, realizations]);
            let mm = truth.m_max_of(t);
            mmax.push(vec![t, mm * noise(sd), mm * sd, realizations]);
            let s = truth.sigma(mm, t, delta);
            smax.push(vec![t, s * noise(0.03), s * 0.03, realizations]);
            // exact sizes
            let mut rows_n = Vec::new();
            for m in 1..=truth.m_max {
                let mf = m as f64;
                let n = truth.n(mf, t, delta);
                let count = (n * truth.samples).floor();
                if count < 1.0 {
                    continue;
                }
                let sd = (1.0 / count.sqrt()).max(truth.floor);
                number.push(vec![t, mf, n * noise(sd), n * sd, count]);
                rows_n.push((mf, n, count));
                let s = truth.sigma(mf, t, delta);
                if m >= 2 {
                    sigma.push(vec![t, mf, s * noise(sd), s * sd, count]);
                } else {
                    sigma.push(vec![t, mf, 0.0, 0.0, count]);
                }
                let u = truth.uc2(t);
                uc2.push(vec![t, mf, u * noise(sd), u * sd, count]);
                let w = truth.wf(mf, t, delta);
                frag.push(vec![t, mf, w * noise(sd), w * sd, count]);
            }
            // logarithmic bins, four per octave as the run writes them: edges
            // floor(2^(k/4)), bin [edge_k, edge_(k+1) - 1]
            let mut k = 0;
            let mut lo = 1usize;
            while lo <= truth.m_max {
                let mut next = lo;
                while next <= lo {
                    k += 1;
                    next = 2f64.powf(f64::from(k) / 4.0).floor() as usize;
                }
                let hi = (next - 1).min(truth.m_max);
                let inb: Vec<&(f64, f64, f64)> = rows_n
                    .iter()
                    .filter(|r| r.0 >= lo as f64 && r.0 <= hi as f64)
                    .collect();
                let count: f64 = inb.iter().map(|r| r.2).sum();
                if count >= 1.0 {
                    let ntot: f64 = inb.iter().map(|r| r.1).sum();
                    let m_mean = inb.iter().map(|r| r.0 * r.1).sum::<f64>() / ntot;
                    let width = (hi - lo + 1) as f64;
                    let sd = (1.0 / count.sqrt()).max(truth.floor);
                    let nb = ntot / width;
                    number_b.push(
                        vec![lo as f64, hi as f64, m_mean, nb * noise(sd), nb * sd, count]
                            .into_iter()
                            .fold(vec![t], |mut v, x| {
                                v.push(x);
                                v
                            }),
                    );
                    let sb = inb
                        .iter()
                        .map(|r| truth.sigma(r.0, t, delta) * r.1)
                        .sum::<f64>()
                        / ntot;
                    let u = truth.uc2(t);
                    uc2_b.push(vec![
                        t,
                        lo as f64,
                        hi as f64,
                        m_mean,
                        u * noise(sd),
                        u * sd,
                        count,
                    ]);
                    if sb > 0.0 {
                        sigma_b.push(vec![
                            t,
                            lo as f64,
                            hi as f64,
                            m_mean,
                            sb * noise(sd),
                            sb * sd,
                            count,
                        ]);
                    }
                }
                lo = next;
            }
        }
        for (name, t) in [
            (TableId::Energy, &energy),
            (TableId::LargestSize, &mmax),
            (TableId::LargestSigma, &smax),
            (TableId::ClusterNumber, &number),
            (TableId::Sigma, &sigma),
            (TableId::Uc2, &uc2),
            (TableId::Fragmentation, &frag),
            (TableId::ClusterNumberBinned, &number_b),
            (TableId::SigmaBinned, &sigma_b),
            (TableId::Uc2Binned, &uc2_b),
        ] {
            std::fs::write(cdir.join(name.file_name()), t.to_csv()).unwrap();
        }
    }
}
