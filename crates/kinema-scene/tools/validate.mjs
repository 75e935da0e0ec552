// Validates glTF/GLB files with the Khronos glTF-Validator (npm gltf-validator).
// Usage: NODE_PATH=$(npm root -g) node crates/kinema-scene/tools/validate.mjs FILE...
// Prints one line per file (errors, warnings, infos) and the first messages;
// exits 1 when any file has an error.
import { createRequire } from "module";
import { readFileSync } from "fs";
const require = createRequire(import.meta.url);
const validator = require(require.resolve("gltf-validator", { paths: [process.env.NODE_PATH || ""] }));

let failed = false;
for (const file of process.argv.slice(2)) {
  const report = await validator.validateBytes(new Uint8Array(readFileSync(file)), { maxIssues: 100 });
  const i = report.issues;
  console.log(`${file}: ${i.numErrors} errors, ${i.numWarnings} warnings, ${i.numInfos} infos, ${i.numHints} hints`);
  for (const m of i.messages.filter((m) => m.severity <= 1).slice(0, 12)) {
    console.log(`  [${m.severity === 0 ? "error" : "warning"}] ${m.code} ${m.pointer ?? ""}: ${m.message}`);
  }
  if (i.numErrors > 0) failed = true;
}
process.exit(failed ? 1 : 0);
