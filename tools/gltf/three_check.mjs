// Loads glTF files with three.js GLTFLoader inside headless Chromium (a real client) and prints
// what it saw: animation count and durations, skinned meshes, bones. Serves this folder and the
// files on 127.0.0.1 for the page. Usage: node three_check.mjs FILE.glb...
// Environment: CHROMIUM (default /usr/bin/chromium).
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const here = path.dirname(fileURLToPath(import.meta.url));
const files = process.argv.slice(2).map((f) => path.resolve(f));
const page = `<!doctype html><html><head><meta charset="utf-8">
<script type="importmap">{"imports": {"three": "/three/build/three.module.js"}}</script></head>
<body><pre id="out">pending</pre><script type="module">
import { GLTFLoader } from '/three/examples/jsm/loaders/GLTFLoader.js';
const out = document.getElementById('out');
const url = new URLSearchParams(location.search).get('file');
new GLTFLoader().load(url, (gltf) => {
  let skinned = 0, bones = 0;
  gltf.scene.traverse((o) => { if (o.isSkinnedMesh) skinned++; if (o.isBone) bones++; });
  out.textContent = JSON.stringify({ ok: true, animations: gltf.animations.length,
    durations: gltf.animations.map((a) => a.duration), names: gltf.animations.map((a) => a.name),
    skinnedMeshes: skinned, bones, extras: gltf.asset.extras ?? null });
}, undefined, (e) => { out.textContent = JSON.stringify({ ok: false, error: String(e) }); });
</script></body></html>`;

const server = http.createServer((req, res) => {
  const u = new URL(req.url, 'http://127.0.0.1');
  let p;
  if (u.pathname === '/check.html') return res.end(page);
  if (u.pathname.startsWith('/three/')) p = path.join(here, 'node_modules', u.pathname);
  else if (u.pathname.startsWith('/file/')) p = files[Number(u.pathname.slice(6))];
  if (!p || !fs.existsSync(p)) { res.statusCode = 404; return res.end(); }
  res.setHeader('Content-Type', p.endsWith('.js') ? 'text/javascript' : 'application/octet-stream');
  fs.createReadStream(p).pipe(res);
});
await new Promise((r) => server.listen(0, '127.0.0.1', r));
const port = server.address().port;
let failed = 0;
for (let i = 0; i < files.length; ++i) {
  const chromium = process.env.CHROMIUM || '/usr/bin/chromium';
  const dir = fs.mkdtempSync('/tmp/mojo-chromium-');
  // spawnSync would block the server: run chromium asynchronously.
  const result = await new Promise((resolve) => {
    import('node:child_process').then(({ execFile }) => {
      execFile(chromium, ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic',
        '--no-first-run', '--disable-background-networking', '--disable-component-update',
        '--disable-sync', `--user-data-dir=${dir}`, '--virtual-time-budget=20000', '--dump-dom',
        `http://127.0.0.1:${port}/check.html?file=/file/${i}`],
        { timeout: 120000, maxBuffer: 1 << 24 }, (err, stdout, stderr) => resolve({ err, stdout, stderr }));
    });
  });
  fs.rmSync(dir, { recursive: true, force: true });
  const m = /<pre id="out">([^<]*)<\/pre>/.exec(result.stdout || '');
  let report = { ok: false, error: result.err ? String(result.err) : 'no result in the page' };
  if (m) { try { report = JSON.parse(m[1].replace(/&quot;/g, '"').replace(/&amp;/g, '&')); } catch (e) { report = { ok: false, error: m[1] }; } }
  report.file = files[i];
  console.log(JSON.stringify(report));
  if (!report.ok) failed++;
}
server.close();
process.exit(failed ? 1 : 0);
