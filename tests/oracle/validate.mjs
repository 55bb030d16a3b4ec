// Runs the Khronos glTF-Validator (npm `gltf-validator`) over the files named on the
// command line and prints one JSON object: file -> {errors: [...], warnings: [...]},
// each issue as {code, pointer}. External resources are read relative to the file.
// Used by tests/tests/gltf_validator.rs as the oracle for the engine's own checks.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

const report = {};
for (const file of process.argv.slice(2)) {
  const bytes = new Uint8Array(await readFile(file));
  const base = path.dirname(file);
  let result;
  try {
    result = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 0,
      externalResourceFunction: async (uri) =>
        new Uint8Array(await readFile(path.join(base, decodeURIComponent(uri)))),
    });
  } catch (e) {
    report[file] = { fatal: String(e), errors: [], warnings: [] };
    continue;
  }
  const issues = (severity) =>
    result.issues.messages
      .filter((m) => m.severity === severity)
      .map((m) => ({ code: m.code, pointer: m.pointer ?? "", message: m.message }));
  report[file] = { errors: issues(0), warnings: issues(1) };
}
process.stdout.write(JSON.stringify(report, null, 1) + "\n");
