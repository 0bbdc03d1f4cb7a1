//! Lab pipeline speed: import and analyse a 1 M-row load-frame record (budget: at most 2 s
//! in release). Run with `cargo bench --bench pipeline`.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use triax::analysis::{AnalysisProfile, analyze};
use triax::labdata::synth::{SynthSpec, write_load_frame_file};
use triax::labdata::{ImportOptions, import_bytes};

/// A 1 M-row hydrostone record at 300 psi (time, load in lbf, displacement in in, confining
/// in psi, radial strain in %), as a load frame would write it.
fn million_row_file() -> String {
    write_load_frame_file(&SynthSpec {
        rows: 1_000_000,
        ..SynthSpec::default()
    })
}

fn pipeline(c: &mut Criterion) {
    let text = million_row_file();
    let path = Path::new("hydrostone_1M.txt");
    let mut group = c.benchmark_group("lab_pipeline_1M_rows");
    group.sample_size(10);
    group.bench_function("import", |b| {
        b.iter(|| {
            import_bytes(path, black_box(text.as_bytes()), &ImportOptions::default()).unwrap()
        })
    });
    group.bench_function("import_and_analyze", |b| {
        b.iter(|| {
            let record =
                import_bytes(path, black_box(text.as_bytes()), &ImportOptions::default()).unwrap();
            analyze(&[record], &AnalysisProfile::default()).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, pipeline);
criterion_main!(benches);
