// Bundles viewer.js with three.js and Spark into one classic script (an IIFE
// defining window.SalientViewer), licence comments kept at its end.
//   node bundle.js OUTPUT_JS
"use strict";
const path = require("path");
const esbuild = require("esbuild");

const output = process.argv[2];
if (!output) {
  console.error("usage: node bundle.js OUTPUT_JS");
  process.exit(2);
}
esbuild.buildSync({
  entryPoints: [path.join(__dirname, "viewer.js")],
  bundle: true,
  format: "iife",
  globalName: "SalientViewer",
  minify: true,
  legalComments: "eof",
  logLevel: "warning",
  outfile: output,
});
