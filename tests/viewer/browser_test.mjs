// Loads viewer pages in headless Chromium (puppeteer-core, no browser download) and checks
// them against their trajectory CSVs, the independent record of the run:
//   - the page loads with no console error or page error, within the time limit;
//   - the WebGL canvas is drawn (pixel variance, several distinct colours);
//   - seeking to a cycle shows the tip the CSV has for the cycle the page reports;
//   - each "next hold / conflict / fault" jump lands on the first cycle of the next such run
//     in the CSV;
//   - names from the files show as text and create no element (no <img>, no script ran).
//
//   node browser_test.mjs --chromium /usr/bin/chromium --dir DIR [--screenshots DIR]
//        [--max-load-ms 3000] NAME...       (DIR/NAME.html and DIR/NAME.csv for each NAME)
import { readFileSync, mkdirSync } from "node:fs";
import { join } from "node:path";
import { createRequire } from "node:module";
import { pathToFileURL } from "node:url";

const require = createRequire(new URL("../../viewer/package.json", import.meta.url));
const puppeteer = require("puppeteer-core");

function option(name, fallback) {
  const i = process.argv.indexOf(`--${name}`);
  return i > 0 ? process.argv[i + 1] : fallback;
}
const names = process.argv.slice(2).filter((a, i, all) => !a.startsWith("--") && !all[i - 1]?.startsWith("--"));
const dir = option("dir"), shots = option("screenshots"), maxLoadMs = Number(option("max-load-ms", "3000"));
let failures = 0;
const fail = (page, msg) => { ++failures; console.log(`FAIL ${page}: ${msg}`); };

/// RFC 4180 fields of one record.
function splitRecord(line) {
  const out = [""];
  let quoted = false;
  for (let i = 0; i < line.length; ++i) {
    const c = line[i];
    if (quoted) {
      if (c !== '"') out[out.length - 1] += c;
      else if (line[i + 1] === '"') { out[out.length - 1] += '"'; ++i; } else quoted = false;
    } else if (c === ",") out.push("");
    else if (c === '"') quoted = true;
    else out[out.length - 1] += c;
  }
  return out;
}

function readCsv(path) {
  const lines = readFileSync(path, "utf8").split("\n").filter((l) => l.length > 0);
  const header = splitRecord(lines[0]);
  const rows = lines.slice(1).map(splitRecord);
  const col = (name) => header.indexOf(name);
  return { header, rows, col };
}

const KIND = { hold: ["hold", "inactive"], conflict: ["infeasible"],
  fault: ["fault", "solver_failure", "verification_failed", "invalid_input", "rejected"] };

/// First cycle after `after` that starts a run of statuses of `kind` (-1: none).
function nextRun(csv, kind, after) {
  const s = csv.col("status");
  for (let k = after + 1; k < csv.rows.length; ++k) {
    const word = csv.rows[k][s];
    if (KIND[kind].includes(word) && (k === 0 || csv.rows[k - 1][s] !== word)) return k;
  }
  return -1;
}

async function canvasStats(page) {
  return page.evaluate(() => {
    // Drawn and read in one task: the drawing buffer is not preserved past compositing.
    window.vfixViewer.seek(window.vfixViewer.state().cycle);
    const gl = document.querySelector("#view3d canvas");
    const c = document.createElement("canvas");
    c.width = gl.width; c.height = gl.height;
    const ctx = c.getContext("2d");
    ctx.drawImage(gl, 0, 0);
    const px = ctx.getImageData(0, 0, c.width, c.height).data;
    let sum = 0, sum2 = 0;
    const colours = new Set();
    for (let i = 0; i < px.length; i += 4) {
      const l = 0.3 * px[i] + 0.59 * px[i + 1] + 0.11 * px[i + 2];
      sum += l; sum2 += l * l;
      if (colours.size < 1000) colours.add((px[i] << 16) | (px[i + 1] << 8) | px[i + 2]);
    }
    const n = px.length / 4;
    return { variance: sum2 / n - (sum / n) ** 2, colours: colours.size };
  });
}

async function checkTip(page, name, csv, cycle) {
  const s = await page.evaluate((c) => window.vfixViewer.seek(c), cycle);
  const row = csv.rows[s.cycle];
  if (s.cycle > cycle) return fail(name, `seek(${cycle}) showed the later cycle ${s.cycle}`);
  const want = ["tip_x", "tip_y", "tip_z"].map((c) => Number(row[csv.col(c)]));
  const err = Math.max(...want.map((w, k) => Math.abs(w - s.tip[k])));
  // Float32 of the offset from the first tip: resolution ~1e-9 m over a metre of travel.
  if (!(err <= 1e-7)) fail(name, `cycle ${s.cycle}: tip ${s.tip} but the CSV has ${want} (error ${err} m)`);
}

async function checkPage(browser, name) {
  const page = await browser.newPage();
  await page.setViewport({ width: 1280, height: 900 });
  const errors = [];
  page.on("console", (m) => { if (m.type() === "error") errors.push(m.text()); });
  page.on("pageerror", (e) => errors.push(String(e)));
  page.on("requestfailed", (r) => errors.push(`request failed: ${r.url()}`));
  const csv = readCsv(join(dir, `${name}.csv`));
  const t0 = Date.now();
  await page.goto(pathToFileURL(join(dir, `${name}.html`)).href, { waitUntil: "load" });
  await page.waitForFunction(() => window.vfixViewer && window.vfixViewer.ready, { timeout: 20000 });
  const loadMs = Date.now() - t0;
  const parts = await page.evaluate(() => window.vfixViewer.timings());
  console.log(`${name}: ${csv.rows.length} cycles, loaded in ${loadMs} ms (in the page: data ${parts.data_ms.toFixed(0)}, 3-D ${parts.scene_ms.toFixed(0)}, plots ${parts.plots_ms.toFixed(0)} ms)`);
  if (loadMs > maxLoadMs) fail(name, `loaded in ${loadMs} ms, more than ${maxLoadMs} ms`);

  const stats = await canvasStats(page);
  if (!(stats.variance > 20 && stats.colours > 8)) fail(name, `3-D canvas looks blank: ${JSON.stringify(stats)}`);

  const n = csv.rows.length;
  for (const c of [0, Math.floor(n / 3), Math.floor((2 * n) / 3), n - 1]) await checkTip(page, name, csv, c);

  for (const kind of Object.keys(KIND)) {
    await page.evaluate(() => window.vfixViewer.seek(0));
    let at = 0;
    for (let hop = 0; hop < 3; ++hop) {
      const want = nextRun(csv, kind, at);
      const got = await page.evaluate((k) => window.vfixViewer.jump(k), kind);
      const shown = (await page.evaluate(() => window.vfixViewer.state())).cycle;
      if (got !== want || (want >= 0 && shown !== want)) fail(name, `next ${kind} after ${at}: page ${got} (shows ${shown}), CSV ${want}`);
      if (want < 0) break;
      await checkTip(page, name, csv, want);
      at = want;
    }
  }

  const dom = await page.evaluate(() => ({ images: document.querySelectorAll("img").length,
    pwned: window.__pwned === 1, text: document.body.innerText, scripts: document.scripts.length }));
  if (dom.images > 0 || dom.pwned) fail(name, `an element was created from a name (img: ${dom.images}, ran: ${dom.pwned})`);
  if (dom.scripts !== 2) fail(name, `${dom.scripts} script elements, expected 2`);
  for (const h of csv.header.filter((h) => h.startsWith("q_")))
    if (!dom.text.includes(h.slice(2))) fail(name, `joint name ${JSON.stringify(h.slice(2))} not shown as text`);

  if (shots) {
    mkdirSync(shots, { recursive: true });
    await page.evaluate((c) => window.vfixViewer.seek(c), Math.floor(n * 0.6));
    await page.screenshot({ path: join(shots, `viewer_${name}.png`) });
  }
  if (errors.length) fail(name, `console errors: ${errors.join(" | ")}`);
  await page.close();
}

const browser = await puppeteer.launch({
  executablePath: option("chromium", "/usr/bin/chromium"), headless: true,
  args: ["--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--allow-file-access-from-files"],
});
try {
  for (const name of names) await checkPage(browser, name);
} finally {
  await browser.close();
}
console.log(failures ? `${failures} failure(s)` : `all ${names.length} pages passed`);
process.exit(failures ? 1 : 0);
