// Building the page's elements.

export function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    // Styles through the CSSOM, which a content policy without 'unsafe-inline' allows.
    if (k === "class") e.className = v; else if (k === "style") e.style.cssText = v;
    else if (k.startsWith("on")) e.addEventListener(k.slice(2), v);
    else if (v !== undefined && v !== null && v !== false) e.setAttribute(k, v === true ? "" : v);
  }
  for (const c of children) if (c != null) e.append(c);
  return e;
}

// A collapsible group of controls; `key` names it for keeping it open across rebuilds.
export function section(title, key, children) {
  return el("details", { "data-key": key, class: "group" }, el("summary", {}, title), ...children.filter(Boolean));
}
