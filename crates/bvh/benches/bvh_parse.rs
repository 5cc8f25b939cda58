//! Parse and write throughput in bytes of BVH text, on the Bandai Namco dance (2.4 MB, 1901
//! frames) and on all 21 shared files together (9.2 MB). Reference on the development
//! machine: the Python library bvhio parses the 21 files at 6.3 MB/s; the goal is 100 MB/s.
//!
//! `cargo bench -p choreo-bvh --bench bvh_parse`; reads `$CHOREO_DATA/bvh`.

use bvh::{Bvh, WriteOptions};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn bvh_dir() -> PathBuf {
    std::env::var_os("CHOREO_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../../../shared/data"))
        })
        .join("bvh")
}

/// The texts of every `.bvh` file under `dir`, sorted by path.
fn all_texts(dir: &Path) -> std::io::Result<Vec<String>> {
    let mut paths = Vec::new();
    for flavour in std::fs::read_dir(dir)? {
        for entry in std::fs::read_dir(flavour?.path())? {
            let path = entry?.path();
            if path.extension().is_some_and(|ext| ext == "bvh") {
                paths.push(path);
            }
        }
    }
    paths.sort();
    paths.iter().map(std::fs::read_to_string).collect()
}

fn parse_and_write(c: &mut Criterion) {
    let dir = bvh_dir();
    let dance_path = dir.join("bandai-namco/dataset-1_dance-short_normal_001.bvh");
    let (Ok(dance), Ok(all)) = (std::fs::read_to_string(&dance_path), all_texts(&dir)) else {
        eprintln!(
            "skipped: no shared BVH files at {} (set CHOREO_DATA)",
            dir.display()
        );
        return;
    };
    let options = WriteOptions::default();
    let parsed = Bvh::parse(&dance).expect("the dance parses");
    let written = parsed.to_bvh_string(&options).expect("the dance writes");

    let mut group = c.benchmark_group("bvh_parse");
    group.throughput(Throughput::Bytes(dance.len() as u64));
    group.bench_function("parse dance", |b| {
        b.iter(|| Bvh::parse(black_box(&dance)).expect("parses"))
    });
    // Throughput in bytes written: 6 decimals make the output a little longer than the input.
    group.throughput(Throughput::Bytes(written.len() as u64));
    let mut buffer = Vec::with_capacity(written.len());
    group.bench_function("write dance", |b| {
        b.iter(|| {
            buffer.clear();
            black_box(&parsed)
                .write(&mut buffer, &options)
                .expect("writes");
        })
    });
    let total: usize = all.iter().map(String::len).sum();
    group.throughput(Throughput::Bytes(total as u64));
    group.bench_function("parse all shared files", |b| {
        b.iter(|| {
            for text in &all {
                Bvh::parse(black_box(text)).expect("parses");
            }
        })
    });
    group.finish();
}

criterion_group!(benches, parse_and_write);
criterion_main!(benches);
