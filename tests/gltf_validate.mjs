// Validate .glb / .gltf files with the Khronos glTF validator (npm package gltf-validator, installed by `npm ci`).
// Usage: node tests/gltf_validate.mjs FILE.glb ...
// Prints one JSON line per file: {"file", "numErrors", "numWarnings", "numInfos", "numHints", "messages": [...]},
// the messages being the first few issues (errors first). Exit status 1 if any file has an error or cannot be
// validated, 2 on bad usage or when the validator is not installed.
import { readFile } from "node:fs/promises";

const SEVERITY = ["error", "warning", "info", "hint"];
const MAX_SHOWN = 5;

let validator;
try {
  validator = await import("gltf-validator");
  validator = validator.default ?? validator;
} catch (err) {
  console.error(`gltf-validator is not installed: run \`npm ci\` in the repository root (${err.message})`);
  process.exit(2);
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error("usage: node tests/gltf_validate.mjs FILE.glb ...");
  process.exit(2);
}

let failed = false;
for (const file of files) {
  let line;
  try {
    const bytes = new Uint8Array(await readFile(file));
    const report = await validator.validateBytes(bytes, { uri: file, maxIssues: 1000 });
    const issues = report.issues;
    const messages = [...issues.messages]
      .sort((a, b) => a.severity - b.severity)
      .slice(0, MAX_SHOWN)
      .map((m) => `${SEVERITY[m.severity] ?? m.severity} ${m.code} ${m.pointer ?? ""}: ${m.message}`);
    line = {
      file,
      validator: report.validatorVersion,
      numErrors: issues.numErrors,
      numWarnings: issues.numWarnings,
      numInfos: issues.numInfos,
      numHints: issues.numHints,
      messages,
    };
    if (issues.numErrors > 0) failed = true;
  } catch (err) {
    line = { file, numErrors: 1, numWarnings: 0, messages: [`cannot validate: ${err?.message ?? err}`] };
    failed = true;
  }
  console.log(JSON.stringify(line));
}
process.exit(failed ? 1 : 0);
