use clarabel::algebra::CscMatrix;
use clarabel::qdldl::{QDLDLFactorisation, QDLDLSettingsBuilder};
fn main() {
    // random sparse quasidefinite KKT: n vars, m rows with 3 nnz each
    let (n, m) = (420usize, 1340usize);
    let mut trip: Vec<(usize, usize, f64)> = Vec::new();
    for j in 0..n {
        trip.push((j, j, 1.0));
    }
    let mut s = 12345u64;
    for r in 0..m {
        for _ in 0..3 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let c = (s >> 33) as usize % n;
            trip.push((c, n + r, 0.5));
        }
        trip.push((n + r, n + r, -1.0));
    }
    trip.sort_by_key(|t| (t.1, t.0));
    trip.dedup_by_key(|t| (t.0, t.1));
    let dim = n + m;
    let mut colptr = vec![0usize; dim + 1];
    for t in &trip {
        colptr[t.1 + 1] += 1;
    }
    for j in 0..dim {
        colptr[j + 1] += colptr[j];
    }
    let rowval: Vec<usize> = trip.iter().map(|t| t.0).collect();
    let nzval: Vec<f64> = trip.iter().map(|t| t.2).collect();
    let k = CscMatrix::new(dim, dim, colptr, rowval, nzval);
    let mut signs = vec![1i8; n];
    signs.extend(std::iter::repeat_n(-1i8, m));
    let mut f =
        QDLDLFactorisation::new(&k, Some(QDLDLSettingsBuilder::default().Dsigns(signs).build().unwrap()))
            .unwrap();
    println!("nnzL {}", f.nnzL());
    let t = std::time::Instant::now();
    for _ in 0..100 {
        f.refactor().unwrap();
    }
    println!("refactor {:.1} us", t.elapsed().as_secs_f64() * 1e4);
    let mut b = vec![1.0; dim];
    let t = std::time::Instant::now();
    for _ in 0..100 {
        f.solve(&mut b);
    }
    println!("solve {:.1} us", t.elapsed().as_secs_f64() * 1e4);
}
