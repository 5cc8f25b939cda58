// Loads a BVH file with three.js's BVHLoader, plays its clip with an AnimationMixer and prints
// the world position of every bone (end sites included) at the requested frames, as JSON:
//
//   node world_positions.mjs FILE.bvh FRAME [FRAME ...]
//
// {"frameTime": s, "frameCount": n,
//  "bones": [{"name": "Hips", "parent": null | index, "endSite": false}, ...],
//  "frames": [{"frame": 0, "positions": [[x, y, z], ...]}, ...]}
//
// Bones are listed in BVHLoader's order: depth first, as in the file, each End Site right after
// the joints above it (BVHLoader names every end site "ENDSITE").
import { readFileSync } from 'node:fs';
import { AnimationMixer, LoopOnce, PropertyBinding, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const [file, ...frameArgs] = process.argv.slice(2);
if (!file || frameArgs.length === 0) {
	console.error('usage: node world_positions.mjs FILE.bvh FRAME [FRAME ...]');
	process.exit(2);
}

const text = readFileSync(file, 'utf8');
const { skeleton, clip } = new BVHLoader().parse(text);
const bones = skeleton.bones;
const root = bones[0];

// three.js's animation system parses a track name "node.property" and treats ':' (and '.', '/',
// '[', ']') as separators, so a clip for "mixamorig:Hips" would bind to nothing. Give bones and
// tracks the same sanitised names; positions do not depend on names.
for (const bone of bones) bone.userData.bvhName = bone.name;
for (const bone of bones) bone.name = PropertyBinding.sanitizeNodeName(bone.name);
for (const track of clip.tracks) {
	const dot = track.name.lastIndexOf('.');
	track.name = PropertyBinding.sanitizeNodeName(track.name.slice(0, dot)) + track.name.slice(dot);
}

const frameTime = clip.tracks.length > 0 && clip.tracks[0].times.length > 1
	? clip.tracks[0].times[1] - clip.tracks[0].times[0]
	: 0;
const frameCount = clip.tracks.length > 0 ? clip.tracks[0].times.length : 0;

const mixer = new AnimationMixer(root);
const action = mixer.clipAction(clip);
// Play once and hold the last frame: with the default LoopRepeat the time of the last frame
// equals the clip's duration and wraps around to frame 0.
action.setLoop(LoopOnce, 1);
action.clampWhenFinished = true;
action.play();

const index = new Map(bones.map((bone, i) => [bone, i]));
const world = new Vector3();
const frames = [];
for (const arg of frameArgs) {
	const frame = Number.parseInt(arg, 10);
	// Keyframe times are stored as float32; sample at the stored time itself.
	const time = clip.tracks.length > 0 ? clip.tracks[0].times[frame] : 0;
	mixer.setTime(time);
	root.updateMatrixWorld(true);
	const positions = bones.map((bone) => {
		bone.getWorldPosition(world);
		return [world.x, world.y, world.z];
	});
	frames.push({ frame, positions });
}

const output = {
	frameTime,
	frameCount,
	bones: bones.map((bone) => ({
		name: bone.userData.bvhName,
		parent: bone.parent && index.has(bone.parent) ? index.get(bone.parent) : null,
		endSite: bone.userData.bvhName === 'ENDSITE' && bone.children.length === 0,
	})),
	frames,
};
process.stdout.write(JSON.stringify(output));
