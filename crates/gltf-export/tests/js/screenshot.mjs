// Shows a .glb in a three.js page in headless Chromium (the system's chromium, WebGL through
// SwiftShader) and saves a PNG of it, as a person would see the file in a glTF viewer:
//
//   node screenshot.mjs FILE.glb OUT.png [FRACTION] [WIDTH] [HEIGHT]
//
// The page plays the file's first animation and stops at FRACTION (0..1, default 0.4) of it;
// the camera frames the skeleton's bones at that moment. Prints a JSON report on stdout:
// {"errors": [...], "skinnedMeshes": n, "bones": n, "time": s}. Nothing is fetched from the
// network: the page, three.js and the file are served to the browser from this folder.
import { chromium } from 'playwright-core';
import { existsSync, readFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const [file, out, fraction = '0.4', width = '640', height = '720'] = process.argv.slice(2);
if (!file || !out) {
	console.error('usage: node screenshot.mjs FILE.glb OUT.png [FRACTION] [WIDTH] [HEIGHT]');
	process.exit(2);
}
const here = dirname(fileURLToPath(import.meta.url));
const executable = process.env.CHROMIUM ??
	(existsSync('/usr/lib/chromium/chromium') ? '/usr/lib/chromium/chromium' : '/usr/bin/chromium');

const page_html = `<!doctype html>
<html><head><meta charset="utf-8"><style>html, body { margin: 0; background: #f4f4f0; }</style>
<script type="importmap">{"imports": {"three": "http://choreo.test/three/build/three.module.js",
"three/addons/": "http://choreo.test/three/examples/jsm/"}}</script></head>
<body><script type="module">
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
const [width, height, fraction] = [${Number(width)}, ${Number(height)}, ${Number(fraction)}];
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setSize(width, height);
renderer.setPixelRatio(1);
document.body.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f0);
scene.add(new THREE.HemisphereLight(0xffffff, 0x8a8070, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 2.2);
sun.position.set(2, 4, 3);
scene.add(sun);
const gltf = await new GLTFLoader().loadAsync('http://choreo.test/model.glb');
scene.add(gltf.scene);
const clip = gltf.animations[0];
const mixer = new THREE.AnimationMixer(gltf.scene);
const action = mixer.clipAction(clip);
action.setLoop(THREE.LoopOnce, 1);
action.clampWhenFinished = true;
action.play();
const time = clip.duration * fraction;
mixer.setTime(time);
gltf.scene.updateMatrixWorld(true);
let skinnedMeshes = 0;
const bones = new THREE.Box3();
let boneCount = 0;
gltf.scene.traverse((object) => {
	if (object.isSkinnedMesh) skinnedMeshes += 1;
	if (object.isBone) { bones.expandByPoint(object.getWorldPosition(new THREE.Vector3())); boneCount += 1; }
});
// The floor under the lowest bone, and a camera a little above the figure's middle, in front.
const size = bones.getSize(new THREE.Vector3());
const centre = bones.getCenter(new THREE.Vector3());
const figure = Math.max(size.x, size.y, size.z);
const grid = new THREE.GridHelper(figure * 4, 16, 0xb8b4a8, 0xd4d0c4);
grid.position.set(centre.x, bones.min.y - figure * 0.03, centre.z);
scene.add(grid);
const camera = new THREE.PerspectiveCamera(35, width / height, figure / 100, figure * 100);
const distance = (figure * 0.75) / Math.tan(THREE.MathUtils.degToRad(35 / 2));
camera.position.set(centre.x + distance * 0.35, centre.y + figure * 0.15, centre.z + distance);
camera.lookAt(centre);
renderer.render(scene, camera);
window.report = { skinnedMeshes, bones: boneCount, time };
</script></body></html>`;

const files = {
	'http://choreo.test/index.html': { body: page_html, contentType: 'text/html' },
	'http://choreo.test/model.glb': { path: resolve(file), contentType: 'model/gltf-binary' },
};
const browser = await chromium.launch({
	executablePath: executable,
	headless: true,
	args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--no-first-run',
		'--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const report = { errors: [] };
try {
	const page = await browser.newPage({ viewport: { width: Number(width), height: Number(height) } });
	page.on('console', (message) => {
		if (message.type() === 'error') report.errors.push(message.text());
	});
	page.on('pageerror', (error) => report.errors.push(String(error)));
	await page.route('**/*', (route) => {
		const url = route.request().url();
		if (files[url]) return route.fulfill(files[url]);
		const three = url.match(/^http:\/\/choreo\.test\/three\/(.*)$/);
		if (three) {
			return route.fulfill({ body: readFileSync(join(here, 'node_modules/three', three[1])), contentType: 'text/javascript' });
		}
		report.errors.push(`unexpected request ${url}`);
		return route.abort();
	});
	await page.goto('http://choreo.test/index.html');
	await page.waitForFunction(() => window.report !== undefined || false, null, { timeout: 60000 }).catch((error) => report.errors.push(String(error)));
	Object.assign(report, await page.evaluate(() => window.report ?? {}));
	await page.locator('canvas').screenshot({ path: out });
} finally {
	await browser.close();
}
process.stdout.write(JSON.stringify(report));
