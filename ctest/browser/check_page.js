// Injected at the top of a copy of the reproduction document's HTML by check_page.cmake and run
// by headless Chromium: the page checks itself from the browser's own view of it and writes the
// result into its DOM (<pre id="page-check">, JSON), which `chromium --dump-dom` hands back.
// EXPECTED (filled in by check_page.cmake): the claim ids of claims.json, and the SHA-256 of
// every figure file of this build the document shows.
(function () {
  const expected = /*EXPECTED*/;
  const errors = [];
  // Resource errors do not bubble: caught in the capture phase, on their element.
  window.addEventListener("error", (e) => {
    if (e.target && e.target !== window)
      errors.push("resource failed to load: " + e.target.tagName.toLowerCase() + " " +
                  String(e.target.src || e.target.href || "").slice(0, 80));
    else
      errors.push("script error: " + e.message);
  }, true);
  window.addEventListener("unhandledrejection", (e) => errors.push("unhandled rejection: " + e.reason));

  async function sha256(url) {
    const bytes = await (await fetch(url)).arrayBuffer();
    const hash = await crypto.subtle.digest("SHA-256", bytes);
    return Array.from(new Uint8Array(hash), (b) => b.toString(16).padStart(2, "0")).join("");
  }
  const visible = (el) => { const r = el.getBoundingClientRect(); return r.width > 0 && r.height > 0; };

  async function check() {
    const fails = [], notes = [];
    // 1. Every image decoded, and each is a figure of this build (by its bytes).
    const figures = Object.entries(expected.figures);
    const seen = new Set();
    for (const img of Array.from(document.images)) {
      const name = (img.getAttribute("alt") || img.getAttribute("src") || "").slice(0, 60);
      if (!img.complete || img.naturalWidth === 0) { fails.push("image not decoded: " + name); continue; }
      let digest = "";
      try { digest = await sha256(img.src); } catch (e) { fails.push("image unreadable: " + name + ": " + e); continue; }
      const match = figures.find(([, h]) => h === digest);
      if (match) seen.add(match[0]);
      else fails.push("image is not a figure file of this build (stale or foreign): " + name);
      notes.push(`image ${img.naturalWidth}x${img.naturalHeight} ${match ? match[0] : digest.slice(0, 12)}`);
    }
    for (const [file] of figures)
      if (!seen.has(file)) fails.push("figure of this build missing from the page: " + file);
    // 2. Every internal link has its target.
    for (const a of Array.from(document.querySelectorAll('a[href^="#"]'))) {
      const id = decodeURIComponent(a.getAttribute("href").slice(1));
      if (id && !document.getElementById(id)) fails.push("link without a target: #" + id);
    }
    // 3. Every claim: a row of the verdict table linking to it, a marked verdict, and its section.
    const table = Array.from(document.querySelectorAll("table")).find((t) =>
        Array.from(t.querySelectorAll("thead th")).some((th) => th.textContent.trim().startsWith("verdict")) &&
        t.querySelector('tbody a[href^="#claim-"]'));
    if (!table) fails.push("no verdict table (a table with a verdict column and claim links)");
    const rows = table ? Array.from(table.querySelectorAll("tbody tr")) : [];
    const linked = new Set();
    for (const tr of rows) {
      const a = tr.querySelector('a[href^="#claim-"]');
      if (a) linked.add(a.getAttribute("href").slice("#claim-".length));
      if (!tr.querySelector(".verdict")) fails.push("verdict table row without a marked verdict: " + tr.textContent.slice(0, 50));
    }
    for (const id of expected.claims) {
      if (!linked.has(id)) fails.push("claim without a row in the verdict table: " + id);
      const section = document.getElementById("claim-" + id);
      if (!section) fails.push("claim without a section: " + id);
      else {
        const item = section.closest("li, p") || section.parentElement;
        if (!item.querySelector(".verdict")) fails.push("claim section without a marked verdict: " + id);
      }
    }
    // 4. The math typeset: MathML elements of non-zero size, and a fraction laid out as one
    //    (numerator above denominator), which only a MathML layout does.
    const maths = Array.from(document.querySelectorAll("math"));
    const unsized = maths.filter((m) => !visible(m)).length;
    if (maths.length < expected.min_math) fails.push(`${maths.length} math elements, fewer than ${expected.min_math}`);
    if (unsized) fails.push(`${unsized} of ${maths.length} math elements have no size`);
    const frac = document.querySelector("mfrac");
    if (!frac || frac.children.length !== 2) fails.push("no fraction (mfrac) in the math");
    else {
      const num = frac.children[0].getBoundingClientRect(), den = frac.children[1].getBoundingClientRect();
      if (!(num.bottom <= den.top + 1)) fails.push("a fraction is not typeset (numerator not above denominator)");
    }
    // 5. No Markdown left unrendered in the text: a heading marker inside a paragraph or a list
    //    item (a heading without its blank line before it).
    for (const el of Array.from(document.querySelectorAll("p, li"))) {
      const text = Array.from(el.childNodes).filter((n) => n.nodeType === Node.TEXT_NODE).map((n) => n.textContent).join(" ");
      const m = text.match(/(^|\s)(#{2,6} \S[^\n]{0,40})/);
      if (m) fails.push("Markdown heading left in the text: " + m[2]);
    }
    notes.push(`${maths.length} math elements, ${document.images.length} images, ${rows.length} verdict rows`);
    for (const e of errors) fails.push(e);
    return { fails, notes };
  }

  window.addEventListener("load", () => {
    check().catch((e) => ({ fails: ["the check raised: " + e], notes: [] })).then((result) => {
      const pre = document.createElement("pre");
      pre.id = "page-check";
      pre.textContent = JSON.stringify(result);
      document.body.appendChild(pre);
    });
  });
})();
