// The phenomenological F of a study's fit, evaluated for any mass fractions (method.md §2.2). The forms are
// not named here: each comes from the pbm schema the server serves (GET /processes/pbm, inputs), whose
// parametric branches of /effectiveness say how F is computed (x-millkin-F; tests/contract/
// registry_schema_test.cpp checks it against the engine's law), so a new form of those shapes needs no edit.

// { form name: its x-millkin-F } from the pbm schema.
export function formsOfSchema(pbmSchema) {
  const forms = {};
  for (const branch of pbmSchema?.properties?.effectiveness?.oneOf ?? []) {
    const name = branch.properties?.form?.const;
    if (name && branch['x-millkin-F']) forms[name] = branch['x-millkin-F'];
  }
  return forms;
}

// F_i for x: class diameters, m: mass fractions, i: the class; described: the form's x-millkin-F, p: its
// parameters by key. s_i = sum over q (all, or the finer q > i) of (x_q/x_i)^e m_q, e the coarser or finer
// exponent (m_i itself for q = i); F_i = s_i^kappa or 1/(1 + kappa s_i).
export function fittedF(described, p, x, m, i) {
  let sum = 0;
  for (let q = described.neighbours === 'finer' ? i + 1 : 0; q < x.length; ++q)
    sum += q === i ? m[q] : (x[q] / x[i]) ** p[q < i ? described.coarser_exponent : described.finer_exponent] * m[q];
  if (described.of_sum === 'saturating') return 1 / (1 + p.kappa * sum);
  if (described.of_sum === 'power') return sum ** p.kappa;
  throw new Error(`x-millkin-F: unknown of_sum '${described.of_sum}'`);
}

// The selected form's parameter values from a study summary's fit, with its x-millkin-F from forms (null
// when the schema does not describe it: no curve), or null when there is no fit.
export function selectedFit(fit, forms) {
  if (!fit || !fit.forms) return null;
  const chosen = fit.forms.find((f) => f.form === fit.form) || fit.forms[0];
  if (!chosen) return null;
  const p = {};
  for (const [k, v] of Object.entries(chosen.parameters)) p[k] = v.value;
  return { form: chosen.form, described: forms[chosen.form] ?? null, parameters: p, rmse: chosen.rmse };
}
