// The phenomenological F of a study's fit, evaluated for any mass fractions (method.md §2; the forms as
// the study's report prints them). x: class diameters, m: mass fractions, i: the class.
export function fittedF(form, p, x, m, i) {
  let sum = 0;
  if (form === 'saturating') {
    for (let q = i + 1; q < x.length; ++q) sum += (x[q] / x[i]) ** p.omega * m[q];
    return 1 / (1 + p.kappa * sum);
  }
  if (form === 'split_power_law') {
    for (let q = 0; q < x.length; ++q)
      sum += q === i ? m[q] : (x[q] / x[i]) ** (q < i ? p.omega_a : p.omega_d) * m[q];
    return sum ** p.kappa;
  }
  for (let q = 0; q < x.length; ++q) sum += (x[q] / x[i]) ** p.omega * m[q];  // power_law
  return sum ** p.kappa;
}

// The selected form's parameter values from a study summary's fit, or null when there is none.
export function selectedFit(fit) {
  if (!fit || !fit.forms) return null;
  const chosen = fit.forms.find((f) => f.form === fit.form) || fit.forms[0];
  if (!chosen) return null;
  const p = {};
  for (const [k, v] of Object.entries(chosen.parameters)) p[k] = v.value;
  return { form: chosen.form, parameters: p, rmse: chosen.rmse };
}
