//! What every row is scored against (the songs, the real dances' scores and features), and
//! the scoring of one row, song by song.

use super::*;

/// Kinetic and geometric feature windows of a set of motions, in motion order.
#[derive(Debug, Clone, Default)]
pub(super) struct Features {
    pub(super) kinetic: FeatureSet,
    pub(super) geometric: FeatureSet,
}

impl Features {
    pub(super) fn of<'a>(
        motions: impl Iterator<Item = &'a PointMotion>,
        config: &FeatureConfig,
        warnings: &mut Vec<String>,
    ) -> Features {
        let mut out = Features::default();
        for motion in motions {
            match motion_features(motion, config, warnings) {
                Ok(f) => {
                    out.kinetic.extend(f.kinetic);
                    out.geometric.extend(f.geometric);
                }
                Err(e) => warnings.push(format!("features: {e}")),
            }
        }
        out
    }
}

/// What every row is scored against: the songs, the ground truth's scores, the reference
/// features and the distances between the real dances.
pub(super) struct Context<'a> {
    pub(super) songs: &'a [EvalSong],
    pub(super) truth: Vec<MotionScores>,
    pub(super) config: FeatureConfig,
    pub(super) reference: Features,
    pub(super) real_distances: BTreeMap<(usize, usize), Option<f64>>,
    pub(super) style: Option<&'a StyleClassifier>,
}

impl<'a> Context<'a> {
    pub(super) fn new(input: &EvalInput<'a>, warnings: &mut Vec<String>) -> Context<'a> {
        let config = FeatureConfig::default();
        let songs = input.songs;
        let mut scratch = Vec::new();
        Context {
            songs,
            truth: songs
                .iter()
                .map(|s| MotionScores::compute(&s.real, &s.music_beats))
                .collect(),
            config,
            reference: Features::of(input.reference.iter(), &config, warnings),
            real_distances: pair_distances(
                &songs.iter().map(|s| Some(&s.real)).collect::<Vec<_>>(),
                &mut scratch,
            ),
            style: input.style,
        }
    }

    /// The song whose beats a row with music offset `shift` uses for song `i`; `None` for a
    /// nonzero offset that comes round to song `i` itself (one song; or, with two songs, the
    /// swapped ground-truth row's "swapped" column), where a swapped score would be the own.
    pub(super) fn music(&self, i: usize, shift: usize) -> Option<&'a EvalSong> {
        let n = self.songs.len();
        if n == 0 || (shift > 0 && shift.is_multiple_of(n)) {
            return None;
        }
        Some(&self.songs[(i + shift) % n])
    }

    pub(super) fn score_row(
        &self,
        name: &str,
        motions: &[Option<&PointMotion>],
        stretched: &[Option<(PointMotion, PointMotion)>],
        shift: usize,
        asked_style: Option<&str>,
    ) -> RowSummary {
        let mut warnings = Vec::new();
        check_length(
            name,
            "motions",
            motions.len(),
            self.songs.len(),
            &mut warnings,
        );
        if !stretched.is_empty() {
            check_length(
                name,
                "stretched",
                stretched.len(),
                self.songs.len(),
                &mut warnings,
            );
        }
        let mut per_song: Vec<SongScores> = (0..self.songs.len())
            .map(|i| {
                let motion = motions.get(i).copied().flatten();
                let pair = stretched.get(i).and_then(Option::as_ref);
                self.score_song(i, motion, pair, shift)
            })
            .collect();
        let style_confusion = self
            .style
            .map(|classifier| style_scores(classifier, motions, asked_style, &mut per_song));
        let songs_available = per_song.iter().filter(|s| s.available).count();
        if songs_available < self.songs.len() {
            warnings.push(format!(
                "{} of {} songs have no dance",
                self.songs.len() - songs_available,
                self.songs.len()
            ));
        }
        let present: Vec<&PointMotion> = (0..self.songs.len())
            .filter_map(|i| motions.get(i).copied().flatten())
            .collect();
        let features = Features::of(present.iter().copied(), &self.config, &mut warnings);
        let (fid_k, div_k) = distribution(
            "kinetic",
            &self.reference.kinetic,
            &features.kinetic,
            &mut warnings,
        );
        let (fid_g, div_g) = distribution(
            "geometric",
            &self.reference.geometric,
            &features.geometric,
            &mut warnings,
        );
        let padded: Vec<Option<&PointMotion>> = (0..self.songs.len())
            .map(|i| motions.get(i).copied().flatten())
            .collect();
        RowSummary {
            name: name.to_string(),
            songs_available,
            mean: mean_scores(per_song.iter().filter(|s| s.available)),
            per_style: per_style(&per_song),
            fid_k,
            fid_g,
            div_k,
            div_g,
            feature_windows: features.kinetic.len(),
            music_sensitivity: music_sensitivity(&padded, &self.real_distances, &mut warnings),
            per_song,
            asked_style: asked_style.map(str::to_string),
            style_confusion,
            warnings: dedup(warnings),
        }
    }

    pub(super) fn score_song(
        &self,
        i: usize,
        motion: Option<&PointMotion>,
        stretched: Option<&(PointMotion, PointMotion)>,
        shift: usize,
    ) -> SongScores {
        let song = &self.songs[i];
        let (own, swapped) = (self.music(i, shift), self.music(i, shift + 1));
        let mut out = SongScores {
            song: song.name.clone(),
            style: song.style.clone(),
            own_music: own.map(|s| s.name.clone()),
            swapped_music: swapped.map(|s| s.name.clone()),
            ..SongScores::default()
        };
        let Some(motion) = motion else {
            return out;
        };
        out.available = true;
        let mut w = Vec::new();
        if own.is_none() {
            w.push("no song to score against".into());
        }
        if swapped.is_none() {
            w.push("only one song: no swapped song".into());
        }
        let scores = MotionScores::compute(motion, own.map_or(&[][..], |s| &s.music_beats));
        w.extend(scores.warnings.iter().cloned());
        let kinematic = kinematic_beats(motion, &mut Vec::new());
        let music = |song: Option<&EvalSong>, w: &mut Vec<String>| {
            song.map(|s| {
                music_scores(
                    kinematic.as_deref(),
                    scores.tempo_period_s,
                    motion.duration(),
                    &s.music_beats,
                    w,
                )
            })
            .unwrap_or_default()
        };
        let own_music = music(own, &mut Vec::new());
        let swapped_music = music(swapped, &mut w);
        out.scores = combine(&scores, &self.truth[i], &own_music, &swapped_music, &mut w);
        if let Some(pair) = stretched {
            let test = slow_fast(motion, pair, &mut w);
            out.scores.slow_fast_error = mean_some([test.error_slow, test.error_fast]);
            out.scores.slow_fast_within_5pct = test
                .error_slow
                .zip(test.error_fast)
                .map(|(a, b)| indicator(a.max(b) <= TOLERANCE));
            out.slow_fast = Some(test);
        }
        out.warnings = dedup(w);
        out
    }

    pub(super) fn reference_halves(
        &self,
        warnings: &mut Vec<String>,
    ) -> (Option<f64>, Option<f64>) {
        let mut halves = |set: &[Vec<f64>]| {
            fid_halves(set, warnings).unwrap_or_else(|e| {
                warnings.push(format!("FID of halves: {e}"));
                None
            })
        };
        (
            halves(&self.reference.kinetic),
            halves(&self.reference.geometric),
        )
    }
}

/// Sets every available song's style share (recognised as `asked`, else as the song's style)
/// and gives the row's confusion of target against recognised style.
pub(super) fn style_scores(
    classifier: &StyleClassifier,
    motions: &[Option<&PointMotion>],
    asked: Option<&str>,
    per_song: &mut [SongScores],
) -> StyleConfusion {
    let mut dances = Vec::new();
    for (song, motion) in per_song.iter_mut().zip(motions) {
        let Some(motion) = motion else { continue };
        let target = asked.unwrap_or(&song.style).to_string();
        if let Some(classes) = window_styles(classifier, motion, &mut song.warnings) {
            song.scores.style_share = share_as(classifier, &classes, &target, &mut song.warnings);
            dances.push((target, classes));
        }
    }
    StyleConfusion::of(
        classifier,
        dances.iter().map(|(s, c)| (s.as_str(), c.as_slice())),
    )
}

pub(super) fn check_length(
    row: &str,
    what: &str,
    len: usize,
    songs: usize,
    warnings: &mut Vec<String>,
) {
    if len != songs {
        warnings.push(format!(
            "row {row:?}: {len} {what} for {songs} songs (missing ones count as not available, \
             extra ones are ignored)"
        ));
    }
}
