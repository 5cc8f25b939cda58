//! Dancing as a character: the generated dance retargeted onto the character's own skeleton
//! (crate [`retarget`]) before it is returned.

use crate::DanceOptions;
use crate::error::{ModelError, Result};
use crate::generator::{Choreographer, GeneratedDance};
use bvh::{Bvh, Skeleton};
use retarget::RetargetOptions;
use std::path::Path;

/// A character to dance as: its skeleton (hierarchy, offsets, channel orders) and how the
/// dance's joints are matched to it.
#[derive(Debug, Clone, PartialEq)]
pub struct Character {
    /// The character's skeleton.
    pub skeleton: Skeleton,
    /// The joint map and other retargeting options.
    pub options: RetargetOptions,
}

impl Character {
    /// The character of a BVH file: its hierarchy (its frames are not used), with the name
    /// table's joint matching.
    pub fn from_bvh(path: impl AsRef<Path>) -> Result<Character> {
        Ok(Character {
            skeleton: Bvh::from_path(path.as_ref())?.skeleton,
            options: RetargetOptions::default(),
        })
    }

    /// `dance` put on this character; its `retargeted` report says which joints follow which.
    pub fn perform(&self, dance: GeneratedDance) -> Result<GeneratedDance> {
        let retargeted = retarget::retarget(&dance.motion, &self.skeleton, &self.options)
            .map_err(ModelError::from)?;
        Ok(GeneratedDance {
            motion: retargeted.bvh,
            retargeted: Some(retargeted.report),
            ..dance
        })
    }
}

impl Choreographer {
    /// Dances to the song file `audio` as `character`: [`Choreographer::dance`], then the
    /// dance retargeted onto the character's skeleton.
    ///
    /// ```no_run
    /// use choreo_model::{Character, Choreographer, DanceOptions, Method};
    ///
    /// let choreographer = Choreographer::builtin(Method::Choreography)?;
    /// let character = Character::from_bvh("mixamo_rig.bvh")?;
    /// let dance = choreographer.dance_as("song.mp3", &DanceOptions::default(), &character)?;
    /// dance.motion.save("dance.bvh", &choreo_model::bvh::WriteOptions::default())?;
    /// # Ok::<(), Box<dyn std::error::Error>>(())
    /// ```
    pub fn dance_as(
        &self,
        audio: impl AsRef<Path>,
        options: &DanceOptions,
        character: &Character,
    ) -> Result<GeneratedDance> {
        character.perform(self.dance(audio, options)?)
    }
}
