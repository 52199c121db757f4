// Submit: pick a process, start from one of its examples, edit, submit. The server's validation errors
// are listed at their JSON pointer; clicking one selects that field in the editor.
import { api } from './api.js';
import { el, problemText } from './util.js';

// Where the field a JSON pointer names starts in the text: each segment's key (or array element) is
// looked for after the previous one. Good enough for the pretty-printed specs people edit here.
export function locatePointer(text, pointer) {
  let value;
  try { value = JSON.parse(text); } catch { return null; }
  let at = 0, end = 0;
  const segments = pointer.split('/').slice(1).map((s) => s.replace(/~1/g, '/').replace(/~0/g, '~'));
  for (const seg of segments) {
    if (Array.isArray(value)) {
      // skip to the opening bracket, then over `seg` elements at depth 1
      at = text.indexOf('[', at);
      if (at < 0) return null;
      let depth = 0, index = 0, k = at;
      for (; k < text.length; ++k) {
        const c = text[k];
        if (c === '[' || c === '{') ++depth;
        else if (c === ']' || c === '}') --depth;
        else if (c === ',' && depth === 1) ++index;
        if (index === Number(seg)) break;
      }
      at = k + 1;
      end = at;
      value = value[Number(seg)];
    } else if (value && typeof value === 'object') {
      const key = `"${seg}"`;
      const found = text.indexOf(key, at);
      if (found < 0) return null;
      at = found;
      end = found + key.length;
      value = value[seg];
    } else {
      return null;
    }
  }
  return { start: at, end };
}

export async function submitView(main, params) {
  const [{ processes }, examples] = await Promise.all([api.processes(), api.examples().catch(() => ({}))]);
  const processSelect = el('select', { id: 'process' }, processes.map((p) => el('option', { value: p.id }, p.id)));
  const exampleSelect = el('select', { id: 'example' });
  const editor = el('textarea', { id: 'spec', spellcheck: 'false' });
  const errors = el('div', { id: 'errors', class: 'errors' });
  const submit = el('button', { id: 'submit' }, 'Submit');
  const description = el('p', { class: 'note' });
  main.append(el('h2', {}, 'Submit a job'),
    el('p', {}, el('label', {}, 'Process ', processSelect), ' ', el('label', {}, 'start from ', exampleSelect)),
    description,
    el('div', { class: 'editor' }, editor, el('div', {}, submit, errors)));

  const loadExample = async () => {
    errors.replaceChildren();
    editor.value = exampleSelect.value ? await api.exampleText(exampleSelect.value) : '{}';
  };
  const chooseProcess = async () => {
    const id = processSelect.value;
    const p = processes.find((q) => q.id === id);
    description.textContent = p ? p.description : '';
    exampleSelect.replaceChildren(...(examples[id] || []).map((f) => el('option', { value: f }, f)));
    await loadExample();
  };
  processSelect.addEventListener('change', chooseProcess);
  exampleSelect.addEventListener('change', loadExample);
  if (params.get('process')) processSelect.value = params.get('process');
  await chooseProcess();

  submit.addEventListener('click', async () => {
    submit.disabled = true;
    errors.replaceChildren(el('p', {}, 'submitting…'));
    try {
      const job = await api.submit(processSelect.value, editor.value);
      location.hash = `#/job/${job.jobID}`;
    } catch (e) {
      const list = (e.problem && e.problem.errors) || [];
      errors.replaceChildren(el('p', { class: 'problem' }, problemText(e)),
        el('ul', {}, list.map((f) => el('li', {
          class: 'field-error', dataset: { pointer: f.pointer },
          onclick: () => {
            const where = locatePointer(editor.value, f.pointer);
            if (!where) return;
            editor.focus();
            editor.setSelectionRange(where.start, where.end);
            // Chromium does not scroll a textarea to a selection set from script: bring its line into view.
            const line = editor.value.slice(0, where.start).split('\n').length - 1;
            const height = parseFloat(getComputedStyle(editor).lineHeight) || 15;
            editor.scrollTop = Math.max(0, (line - 3) * height);
          },
        }, el('code', {}, f.pointer || '/'), ': ', f.reason))));
      // The first bad field is selected at once, so it is in view where it is.
      if (list[0]) errors.querySelector('li').click();
    } finally {
      submit.disabled = false;
    }
  });
  return () => {};
}
