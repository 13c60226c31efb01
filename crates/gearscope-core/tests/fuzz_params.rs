//! Fuzzing the parameter parser and `--set`: a fixed number of deterministic random inputs
//! (mutations of the default file, random overrides, random bytes) must each give a parameter
//! set or an error, never a panic, and every accepted set must validate.
use gearscope_core::params::{Params, DEFAULT_PARAMS_TOML, FIELDS};

struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
    fn pick<'a>(&mut self, v: &[&'a str]) -> &'a str {
        v[self.below(v.len())]
    }
}

const CASES: usize = 20_000;

/// Values that sit on the edges of parsing and of the rules.
const VALUES: &[&str] = &[
    "0",
    "-0",
    "1",
    "-1",
    "50",
    "50.0",
    "5e1",
    "1e-400",
    "1e309",
    "-1e309",
    "inf",
    "-inf",
    "nan",
    "NaN",
    "1e308",
    "4.9e-324",
    "2.2e-308",
    "0x10",
    "1_000",
    "",
    " ",
    "true",
    "false",
    "1e",
    ".",
    "-",
    "+",
    "1.5e-5",
    "99999999999999999999",
    "100000",
    "100001",
    "0.5",
    "1.0000000001",
    "\"3\"",
    "[1]",
    "{}",
    "1e-5 # c",
    "é",
    "\u{0}",
];

fn check(p: Result<Params, gearscope_core::params::ParamError>) {
    match p {
        Ok(p) => {
            // What is accepted is valid and survives a round trip through its file.
            p.validate().expect("accepted sets validate");
            let again = Params::from_toml_str(&p.to_toml_string()).expect("round trip");
            assert_eq!(again, p);
        }
        Err(e) => {
            let m = e.to_string();
            assert!(
                !m.is_empty() && m.len() < 5000,
                "message of {} bytes",
                m.len()
            );
        }
    }
}

#[test]
fn random_overrides_never_panic() {
    let mut rng = Rng(0x2545_f491_4f6c_dd1d);
    let keys: Vec<&str> = FIELDS
        .iter()
        .map(|f| f.key)
        .chain(["gear", "mesh.", ".b", "x.y", ""])
        .collect();
    for _ in 0..CASES {
        let n = 1 + rng.below(3);
        let overrides: Vec<String> = (0..n)
            .map(|_| match rng.below(4) {
                0 => rng.pick(&keys).to_string(),
                1 => format!("{}={}", rng.pick(&keys), rng.pick(VALUES)),
                2 => format!("{} = {}", rng.pick(&keys), rng.pick(VALUES)),
                _ => format!("{}=={}", rng.pick(&keys), rng.pick(VALUES)),
            })
            .collect();
        let mut p = Params::default_set();
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            p.apply_overrides(&overrides).map(|()| p.clone())
        }));
        match r {
            Ok(r) => check(r),
            Err(_) => panic!("apply_overrides panicked on {overrides:?}"),
        }
    }
}

#[test]
fn mutated_files_never_panic() {
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let lines: Vec<&str> = DEFAULT_PARAMS_TOML.lines().collect();
    for case in 0..CASES {
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        for _ in 0..1 + rng.below(3) {
            let i = rng.below(out.len());
            match rng.below(6) {
                // A value replaced by an edge value.
                0 | 1 => {
                    if let Some((k, _)) = out[i].split_once('=') {
                        out[i] = format!("{k}= {}", rng.pick(VALUES));
                    }
                }
                // A line dropped or doubled.
                2 => {
                    out.remove(i);
                }
                3 => {
                    let l = out[i].clone();
                    out.insert(i, l);
                }
                // Random bytes in a line.
                4 => {
                    let junk: String = (0..rng.below(12))
                        .map(|_| char::from(32 + rng.below(95) as u8))
                        .collect();
                    out[i].push_str(&junk);
                }
                // A section header garbled.
                _ => out[i] = format!("[{}]", rng.pick(&["gear", "mesh", "x", "", "[gear]"])),
            }
        }
        let text = out.join("\n");
        let r = std::panic::catch_unwind(|| Params::from_toml_str(&text));
        match r {
            Ok(r) => check(r),
            Err(_) => panic!("case {case}: from_toml_str panicked on:\n{text}"),
        }
    }
}
