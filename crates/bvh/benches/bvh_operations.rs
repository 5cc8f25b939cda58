//! Throughput of the motion operations on the Bandai Namco dance (1901 frames, 22 joints):
//! forward kinematics, quaternion features, the way back, rotation order and resampling.
//!
//! `cargo bench -p choreo-bvh --bench bvh_operations`; reads `$CHOREO_DATA/bvh`.

use test_support::bvh_files as shared_files;

use bvh::Bvh;
use bvh::rotations::EulerOrder;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

fn dance() -> Option<Bvh> {
    let path = shared_files::bvh_dir()?.join("bandai-namco/dataset-1_dance-short_normal_001.bvh");
    Some(Bvh::from_path(&path).unwrap_or_else(|error| panic!("{error}")))
}

fn operations(c: &mut Criterion) {
    let Some(bvh) = dance() else {
        return;
    };
    let features = bvh.quaternions();
    let mut group = c.benchmark_group("bvh_operations");
    group.throughput(Throughput::Elements(bvh.motion.frame_count() as u64));
    group.bench_function("world_positions", |b| {
        b.iter(|| black_box(&bvh).world_positions())
    });
    group.bench_function("quaternions", |b| b.iter(|| black_box(&bvh).quaternions()));
    group.bench_function("from_quaternions", |b| {
        b.iter(|| {
            Bvh::from_quaternions(
                &bvh.skeleton,
                black_box(&features.values),
                30.0,
                EulerOrder::ZXY,
            )
        })
    });
    group.bench_function("with_rotation_order", |b| {
        b.iter(|| black_box(&bvh).with_rotation_order(EulerOrder::XYZ))
    });
    group.bench_function("resample_26", |b| b.iter(|| black_box(&bvh).resample(26.0)));
    group.finish();
}

criterion_group!(benches, operations);
criterion_main!(benches);
