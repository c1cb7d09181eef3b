// Copies the chart library from node_modules into public/vendor/, the folder the
// server serves, so the page needs neither Node nor a CDN at run time.
import { copyFileSync, mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const web = join(dirname(fileURLToPath(import.meta.url)), '..');
const vendor = join(web, 'public', 'vendor');
mkdirSync(vendor, { recursive: true });
const files = [
  ['uplot/dist/uPlot.iife.min.js', 'uPlot.iife.min.js'],
  ['uplot/dist/uPlot.min.css', 'uPlot.min.css'],
  ['uplot/LICENSE', 'uPlot.LICENSE'],
];
for (const [from, to] of files) copyFileSync(join(web, 'node_modules', from), join(vendor, to));
console.log(`copy-vendor: uPlot copied into ${vendor}`);
