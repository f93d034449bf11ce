// Bundles the viewer (three.js, uPlot and our sources) with esbuild and inlines script and
// styles into one template page, dist/template.html. The C++ writer (src/viewer/) replaces
// the data placeholder with the run's JSON; nothing is fetched when the page opens.
//
//   node build.mjs [--out FILE]      (default: dist/template.html)
import { build } from "esbuild";
import { readFileSync, writeFileSync, mkdirSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const outIndex = process.argv.indexOf("--out");
const out = outIndex > 0 ? process.argv[outIndex + 1] : join(here, "dist", "template.html");

async function bundle(entry, loader) {
  const r = await build({
    entryPoints: [join(here, entry)], bundle: true, minify: true, write: false, format: "iife",
    target: "es2020", legalComments: "eof", loader, logLevel: "warning",
  });
  return r.outputFiles[0].text;
}

const script = await bundle("src/main.js");
const style = await bundle("src/style.css", { ".css": "css" });
// The script must not end its own <script> element; esbuild escapes "</script" in strings.
if (/<\/script/i.test(script)) throw new Error("bundle contains </script");
const page = readFileSync(join(here, "src", "template.html"), "utf8")
  .replace("/*VFIX_STYLE*/", () => style.trim())
  .replace("/*VFIX_SCRIPT*/", () => script.trim());
mkdirSync(dirname(out), { recursive: true });
writeFileSync(out, page);
console.log(`viewer: ${out} (${page.length} bytes)`);
