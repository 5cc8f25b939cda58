// Loads a .glb or .gltf file with three.js's GLTFLoader (parsed from memory: no browser, no
// network), plays its first animation with an AnimationMixer and prints the world position of
// every glTF node at the requested frames, as JSON:
//
//   node world_positions.mjs FILE.glb FRAME [FRAME ...]
//
// {"frameCount": n, "times": [s, ...],
//  "nodes": [{"name": "Hips", "isBone": true}, ...],   (glTF node order)
//  "skinnedMeshes": m,
//  "frames": [{"frame": 0, "positions": [[x, y, z], ...]}, ...]}
import { readFileSync } from 'node:fs';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';

const [file, ...frameArgs] = process.argv.slice(2);
if (!file || frameArgs.length === 0) {
	console.error('usage: node world_positions.mjs FILE.glb FRAME [FRAME ...]');
	process.exit(2);
}

// An embedded .gltf's buffer (a data: URI) goes through three's FileLoader, which fetches it
// (Node has fetch and reads data: URIs) and reports progress with the browser's ProgressEvent,
// which Node lacks: a plain event stands in.
globalThis.ProgressEvent ??= class ProgressEvent extends Event {
	constructor(type, init = {}) {
		super(type);
		Object.assign(this, init);
	}
};

const bytes = readFileSync(file);
const data = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const gltf = await new Promise((resolve, reject) => new GLTFLoader().parse(data, '', resolve, reject));

// The loader keeps which object it made of which glTF node (its names are sanitised: a
// "mixamorig:Hips" node becomes "mixamorigHips").
const byNode = [];
for (const [object, association] of gltf.parser.associations) {
	if (association && association.nodes !== undefined && object.isObject3D) byNode[association.nodes] = object;
}
const nodeCount = gltf.parser.json.nodes.length;
for (let n = 0; n < nodeCount; n++) {
	if (!byNode[n]) throw new Error(`no object for node ${n}`);
}

const clip = gltf.animations[0];
const times = clip.tracks[0].times;
const mixer = new AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
// Play once and hold the last frame: with LoopRepeat the last frame's time wraps to frame 0.
action.setLoop(LoopOnce, 1);
action.clampWhenFinished = true;
action.play();

let skinnedMeshes = 0;
gltf.scene.traverse((object) => {
	if (object.isSkinnedMesh) skinnedMeshes += 1;
});

const world = new Vector3();
const frames = [];
for (const arg of frameArgs) {
	const frame = Number.parseInt(arg, 10);
	mixer.setTime(times[frame]);
	gltf.scene.updateMatrixWorld(true);
	const positions = byNode.map((object) => {
		object.getWorldPosition(world);
		return [world.x, world.y, world.z];
	});
	frames.push({ frame, positions });
}

process.stdout.write(JSON.stringify({
	frameCount: times.length,
	times: Array.from(times),
	nodes: byNode.map((object) => ({ name: object.name, isBone: Boolean(object.isBone) })),
	skinnedMeshes,
	frames,
}));
