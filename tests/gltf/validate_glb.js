// Usage: node validate_glb.js NODE_MODULES_DIR FILE.glb
// Runs the Khronos glTF validator on a GLB. Prints one JSON line:
// {"errors": N, "warnings": N, "infos": N, "hints": N, "messages": [...errors and warnings...]}
// Exit 0 when validation ran (whatever it found), 2 when it could not run.
'use strict';
const fs = require('fs');
const path = require('path');
const [modulesDir, file] = process.argv.slice(2);
if (!modulesDir || !file) {
  console.error('usage: node validate_glb.js NODE_MODULES_DIR FILE.glb');
  process.exit(2);
}
let validator;
try {
  validator = require(path.join(modulesDir, 'gltf-validator'));
} catch (e) {
  console.error('gltf-validator not found under ' + modulesDir + ': ' + e.message);
  process.exit(2);
}
const bytes = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(bytes, {maxIssues: 0})
    .then((report) => {
      const issues = report.issues;
      const messages = issues.messages.filter((m) => m.severity <= 1).map(
          (m) => ({code: m.code, severity: m.severity, pointer: m.pointer, message: m.message}));
      console.log(JSON.stringify({
        errors: issues.numErrors,
        warnings: issues.numWarnings,
        infos: issues.numInfos,
        hints: issues.numHints,
        messages: messages,
        info_codes: [...new Set(issues.messages.filter((m) => m.severity >= 2).map((m) => m.code))],
      }));
    })
    .catch((e) => {
      console.error('validator failed: ' + e);
      process.exit(2);
    });
