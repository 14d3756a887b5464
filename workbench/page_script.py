"""Scripts the workbench runs in the browser page, beside viser's own client.

viser's GUI has no hook for what its number fields do with text that is no number; :data:`NUMBER_GUARD_JS`
fills that gap, and :func:`script_html` puts a script on the page through viser's HTML element.
"""

from __future__ import annotations

__all__ = ["NUMBER_GUARD_JS", "script_html"]


NUMBER_GUARD_JS = """if (!window.__wbNumberGuard) { window.__wbNumberGuard = true;
const isNum = (e) => e instanceof HTMLInputElement && e.closest('.mantine-NumberInput-root') !== null;
const good = (t) => t.trim() !== '' && Number.isFinite(Number(t)), kept = new WeakMap();
let note = null, owner = null; const drop = () => { if (note) { note.remove(); note = null; owner = null; } };
const place = () => { if (!note) return; const r = owner.getBoundingClientRect();
  if (!owner.isConnected || r.width === 0) { drop(); return; }
  Object.assign(note.style, {left: r.left + 'px', top: r.bottom + 2 + 'px'}); };
const keep = (ev) => { if (isNum(ev.target) && good(ev.target.value)) kept.set(ev.target, ev.target.value); };
const check = (input) => {
  if (good(input.value) || !kept.has(input)) return;
  const before = kept.get(input);
  Object.getOwnPropertyDescriptor(HTMLInputElement.prototype, 'value').set.call(input, before);
  input.dispatchEvent(new Event('input', {bubbles: true}));
  let row = input; while (row && !row.querySelector('label')) row = row.parentElement;
  const label = row ? row.querySelector('label').textContent.trim() : 'This field';
  const inputs = row ? Array.from(row.querySelectorAll('input')).filter(isNum) : [input];
  const m = label.match(/^(.*?)\\s*(\\S+(?:,\\s*\\S+)+)$/), parts = m ? m[2].split(/,\\s*/) : [];
  const i = inputs.indexOf(input);
  const name = inputs.length < 2 ? label : parts.length === inputs.length ? m[1] + ' ' + parts[i] : label + ' #' + (i + 1);
  drop(); note = document.createElement('div'); note.className = 'wb-needs-number'; note.setAttribute('role', 'alert');
  note.textContent = name + ' needs a number: kept ' + before + '.'; owner = input;
  Object.assign(note.style, {position: 'fixed', zIndex: 10000, background: '#fff', color: '#d22',
    font: '12px sans-serif', padding: '1px 4px', border: '1px solid #d22'});
  document.body.appendChild(note); place(); const mine = note; setTimeout(() => { if (note === mine) drop(); }, 6000);
};
document.querySelectorAll('.mantine-NumberInput-root input').forEach((e) => keep({target: e}));
document.addEventListener('focusin', keep, true); document.addEventListener('input', keep, true);
document.addEventListener('focusout', (ev) => { if (isNum(ev.target)) check(ev.target); }, true);
document.addEventListener('keydown', (ev) => { if (ev.key === 'Enter' && isNum(ev.target)) check(ev.target); }, true);
document.addEventListener('scroll', place, true); }"""
"""Run in the browser (once per page): a number field left empty or holding no number (``abc``) shows again the last
number it held, which the server still has, with one line under it saying the field needs a number (for 6 s; it
follows the field when the panel scrolls, and goes when the field does). viser's number
inputs send nothing for such text (they skip what is not a finite number), so the server never hears of it and
the field would stay empty, silently."""


def script_html(js: str) -> str:
    """HTML that runs ``js`` once it is on the page (viser's HTML element sets ``innerHTML``: a ``<script>`` in it
    would not run, an image's ``onload`` does; ``js`` guards against running twice)."""
    code = js.replace("&", "&amp;").replace('"', "&quot;")
    pixel = "data:image/gif;base64,R0lGODlhAQABAIAAAAAAAP///yH5BAEAAAAALAAAAAABAAEAAAIBRAA7"   # 1x1, transparent
    return f'<img alt="" style="display:none" src="{pixel}" onload="{code}" onerror="{code}">'
