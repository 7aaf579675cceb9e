//! Driver for `benches/solver_vs_cholmod.sh`: exports the benchmark matrix (interior cotan
//! Laplacian of a seeded jittered grid) as raw binary CSC for the CHOLMOD side, and times
//! plateau's Cholesky on such a file in a process of its own (so its peak RSS can be measured).
//!
//! Usage (after `--`):
//! - `export DIR NX`: writes `DIR/lap-NX.csc` (`PLCSC001`, u64 n, u64 nnz, i64 col_ptr[n+1],
//!   i64 row_idx[nnz], f64 values[nnz], little endian, full symmetric storage) and
//!   `DIR/lap-NX.xyz` (f64 x, y, z per row, for the nested-dissection ordering).
//! - `solve FILE amd|nd REPS`: symbolic, numeric, solve with 3 RHS and refactor, each timed REPS
//!   times; prints the medians in seconds as one JSON line.

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write;
use std::path::Path;
use std::time::Instant;

use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::Mat;
use plateau::geometry::DVec3;
use plateau::linalg::nested_dissection::nested_dissection;
use plateau::linalg::{Cholesky, CholeskyOptions, SymbolicCholesky, SymmetricOrdering};

fn export(dir: &Path, nx: u32) {
    let (mesh, pos) = common::grid(nx, nx, 0.6, 42);
    let (a, old) = common::restrict(
        &common::cotan_laplacian(&mesh, &pos),
        &common::interior(&mesh),
    );
    let n = a.nrows();
    let nnz = a.val().len();
    let mut buf = Vec::with_capacity(24 + 8 * (n + 1 + 2 * nnz));
    buf.extend_from_slice(b"PLCSC001");
    buf.extend_from_slice(&(n as u64).to_le_bytes());
    buf.extend_from_slice(&(nnz as u64).to_le_bytes());
    for &p in a.symbolic().col_ptr() {
        buf.extend_from_slice(&(p as i64).to_le_bytes());
    }
    for &r in a.symbolic().row_idx() {
        buf.extend_from_slice(&(r as i64).to_le_bytes());
    }
    for &v in a.val() {
        buf.extend_from_slice(&v.to_le_bytes());
    }
    plateau::io::write_atomic(&dir.join(format!("lap-{nx}.csc")), &buf).unwrap();
    let mut xyz = Vec::with_capacity(24 * n);
    for &v in &old {
        for c in pos.as_slice()[v].to_array() {
            xyz.extend_from_slice(&c.to_le_bytes());
        }
    }
    plateau::io::write_atomic(&dir.join(format!("lap-{nx}.xyz")), &xyz).unwrap();
    println!("exported nx={nx}: n={n}, nnz={nnz}");
}

fn read_u64(b: &[u8], at: usize) -> u64 {
    u64::from_le_bytes(b[at..at + 8].try_into().unwrap())
}

fn load(file: &Path) -> (SparseColMat<usize, f64>, Vec<DVec3>) {
    let b = std::fs::read(file).unwrap();
    assert_eq!(&b[..8], b"PLCSC001");
    let (n, nnz) = (read_u64(&b, 8) as usize, read_u64(&b, 16) as usize);
    let mut at = 24;
    let mut take = |k: usize| {
        let v: Vec<u64> = (0..k).map(|i| read_u64(&b, at + 8 * i)).collect();
        at += 8 * k;
        v
    };
    let col_ptr = take(n + 1).into_iter().map(|x| x as usize).collect();
    let row_idx = take(nnz).into_iter().map(|x| x as usize).collect();
    let val = take(nnz).into_iter().map(f64::from_bits).collect();
    let a = SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        val,
    );
    let xyz = std::fs::read(file.with_extension("xyz")).unwrap();
    let f = |i: usize| f64::from_bits(read_u64(&xyz, 8 * i));
    let pts = (0..n)
        .map(|i| DVec3::new(f(3 * i), f(3 * i + 1), f(3 * i + 2)))
        .collect();
    (a, pts)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn solve(file: &Path, ordering: &str, reps: usize) {
    let (a, pts) = load(file);
    let n = a.nrows();
    let t = Instant::now();
    let ordering = match ordering {
        "nd" => SymmetricOrdering::Custom(nested_dissection(a.symbolic(), &pts).unwrap()),
        _ => SymmetricOrdering::Amd,
    };
    let t_nd = t.elapsed().as_secs_f64();
    let opts = CholeskyOptions {
        ordering,
        ..Default::default()
    };
    let mut rng = common::Rng(7);
    let b = Mat::from_fn(n, 3, |_, _| rng.next_f64());
    let (mut ts, mut tn, mut tv, mut tr) = (vec![], vec![], vec![], vec![]);
    let mut factor_len = 0;
    let mut residual = 0.0;
    for _ in 0..reps {
        let t = Instant::now();
        let sym = SymbolicCholesky::new(a.symbolic(), &opts).unwrap();
        ts.push(t.elapsed().as_secs_f64());
        factor_len = sym.factor_len();
        let t = Instant::now();
        let mut chol = Cholesky::factor(&sym, a.as_ref()).unwrap();
        tn.push(t.elapsed().as_secs_f64());
        let mut x = b.clone();
        let t = Instant::now();
        chol.solve_in_place(x.as_mut()).unwrap();
        tv.push(t.elapsed().as_secs_f64());
        let r = &b - a.as_ref() * x.as_ref();
        residual = r.norm_l2() / b.norm_l2();
        if reps > 1 {
            let t = Instant::now();
            chol.refactor(a.as_ref()).unwrap();
            tr.push(t.elapsed().as_secs_f64());
        }
    }
    let tr = if tr.is_empty() { f64::NAN } else { median(tr) };
    println!(
        "{{\"solver\": \"plateau\", \"n\": {n}, \"ordering\": \"{}\", \"nd_ordering_s\": {t_nd:.4}, \"symbolic_s\": {:.4}, \"numeric_s\": {:.4}, \"solve3_s\": {:.4}, \"refactor_s\": {:.4}, \"factor_values\": {factor_len}, \"rel_residual\": {residual:.2e}}}",
        if matches!(opts.ordering, SymmetricOrdering::Amd) { "amd" } else { "nd" },
        median(ts),
        median(tn),
        median(tv),
        tr
    );
    std::io::stdout().flush().unwrap();
}

fn main() {
    faer::set_global_parallelism(faer::Par::Seq);
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with("--"))
        .collect();
    match args.first().map(String::as_str) {
        Some("export") => export(Path::new(&args[1]), args[2].parse().unwrap()),
        Some("solve") => solve(
            Path::new(&args[1]),
            &args[2],
            args.get(3).and_then(|r| r.parse().ok()).unwrap_or(5),
        ),
        _ => eprintln!("usage: solver_peer export DIR NX | solve FILE amd|nd REPS"),
    }
}
