// Validates glTF files with the Khronos glTF-Validator; prints a JSON summary per file and exits
// non-zero when any file has errors. Usage: node validate.mjs FILE.glb...
import fs from 'node:fs';
import validator from 'gltf-validator';

let failed = 0;
for (const path of process.argv.slice(2)) {
  const bytes = new Uint8Array(fs.readFileSync(path));
  const report = await validator.validateBytes(bytes, { uri: path, maxIssues: 100 });
  const summary = {
    file: path,
    errors: report.issues.numErrors,
    warnings: report.issues.numWarnings,
    infos: report.issues.numInfos,
    animations: report.info ? report.info.animationCount : undefined,
    messages: report.issues.messages
      .filter((m) => m.severity <= 1)
      .map((m) => `${m.severity === 0 ? 'error' : 'warning'} ${m.code} ${m.pointer ?? ''}: ${m.message}`),
  };
  console.log(JSON.stringify(summary, null, 1));
  if (report.issues.numErrors > 0) failed += 1;
}
process.exit(failed ? 1 : 0);
