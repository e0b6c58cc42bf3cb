#!/usr/bin/env node
// Validate glTF / GLB files with the Khronos glTF-Validator (npm package `gltf-validator`).
//
//   node tools/validate_gltf.mjs FILE...
//
// Prints one summary line per file (errors, warnings, infos, hints, the codes of the warnings
// and the first few errors with their codes and JSON pointers) and exits 1 when any file has
// errors or cannot be read or parsed. Install the validator first: `npm ci --prefix tools`.

import { readFile } from 'node:fs/promises';
import path from 'node:path';
import { createRequire } from 'node:module';

const require = createRequire(import.meta.url);
let validator;
try {
  validator = require('gltf-validator');
} catch (e) {
  console.error('gltf-validator is not installed: run `npm ci --prefix tools` (or `cd tools && npm install`)');
  process.exit(2);
}

const SHOW_ERRORS = 5;
const SEVERITY = ['error', 'warning', 'info', 'hint'];

async function validateFile(file) {
  const bytes = new Uint8Array(await readFile(file));
  const dir = path.dirname(path.resolve(file));
  const report = await validator.validateBytes(bytes, {
    uri: path.basename(file),
    maxIssues: 0, // 0: unlimited
    externalResourceFunction: async (uri) =>
      new Uint8Array(await readFile(path.resolve(dir, decodeURIComponent(uri)))),
  });
  const issues = report.issues;
  const messages = issues.messages || [];
  const codesOf = (severity) => {
    const counts = new Map();
    for (const m of messages) {
      if (m.severity === severity) counts.set(m.code, (counts.get(m.code) || 0) + 1);
    }
    return [...counts].map(([c, n]) => (n > 1 ? `${c}×${n}` : c));
  };
  let line =
    `${file}: ${issues.numErrors} errors, ${issues.numWarnings} warnings, ` +
    `${issues.numInfos} infos, ${issues.numHints} hints`;
  const warnings = codesOf(1);
  if (warnings.length) line += ` | warnings: ${warnings.join(', ')}`;
  const infos = codesOf(2);
  if (infos.length) line += ` | infos: ${infos.join(', ')}`;
  const errors = messages.filter((m) => m.severity === 0).slice(0, SHOW_ERRORS);
  for (const m of errors) {
    line += `\n  ${SEVERITY[m.severity]} ${m.code} at ${m.pointer ?? '(no pointer)'}: ${m.message}`;
  }
  if (issues.numErrors > errors.length) line += `\n  … and ${issues.numErrors - errors.length} more errors`;
  console.log(line);
  return issues.numErrors === 0;
}

const files = process.argv.slice(2);
if (files.length === 0) {
  console.error('usage: node tools/validate_gltf.mjs FILE...');
  process.exit(2);
}
let ok = true;
for (const file of files) {
  try {
    if (!(await validateFile(file))) ok = false;
  } catch (e) {
    console.log(`${file}: could not validate: ${e}`);
    ok = false;
  }
}
process.exit(ok ? 0 : 1);
