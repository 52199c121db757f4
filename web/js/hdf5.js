// The job's result arrays, read in the browser from its HDF5 download (/jobs/{id}/results.h5) with
// jsfive: the bulky series (PSD at every output time, F_i(t), spectra) are there, not in the JSON summary.
import * as hdf5 from '../vendor/jsfive.mjs';
import { hdf5Href } from './api.js';

export async function resultArrays(jobId) {
  const res = await fetch(hdf5Href(jobId));
  if (!res.ok) throw new Error(`HDF5 download of job ${jobId}: HTTP ${res.status}`);
  const file = new hdf5.File(await res.arrayBuffer(), `${jobId}.h5`);
  return {
    has(name) {
      try { return file.get(name) !== undefined && file.get(name) !== null; } catch { return false; }
    },
    // { shape, values } with values as a plain Array of numbers, row-major.
    get(name) {
      const d = file.get(name);
      if (!d) throw new Error(`job ${jobId} has no array ${name}`);
      return { shape: d.shape, values: Array.from(d.value) };
    },
    // A [rows][columns] array as a list of rows.
    rows(name) {
      const { shape, values } = this.get(name);
      const cols = shape.length > 1 ? shape[1] : values.length;
      const out = [];
      for (let r = 0; r < (shape[0] ?? 1); ++r) out.push(values.slice(r * cols, (r + 1) * cols));
      return out;
    },
  };
}
