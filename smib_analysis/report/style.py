"""The HTML report's stylesheet (inlined in ``index.html``: the report is one file plus its figures).

Layout: a contents sidebar that stays on screen (``position: sticky``, no script) beside the
report; below 900 px the contents sit above the report.  Wide tables and long equations
scroll inside their own box, never the page.  Verdict badges (:mod:`.badges`) carry their word
and a colour.  ``@media print``: no sidebar, no link boxes, figures and equations never split
across pages, a table of more than eight columns on a landscape page, each section's heading kept with what follows.
"""

__all__ = ["CSS"]

CSS = """
*{box-sizing:border-box}
html{scroll-padding-top:.5rem}
body{font-family:system-ui,-apple-system,"Segoe UI",sans-serif;margin:0;color:#1b1b1b;line-height:1.45;
background:#fff;overflow-wrap:break-word}
.skip{position:absolute;left:0;top:0;width:1px;height:1px;overflow:hidden;clip-path:inset(50%)}
.skip:focus{width:auto;height:auto;clip-path:none;background:#fff;padding:.3em;z-index:2}
.layout{display:grid;grid-template-columns:14.5rem minmax(0,1fr);gap:1.6rem;max-width:1480px;margin:0 auto;
padding:0 1rem}
nav.toc{position:sticky;top:0;align-self:start;max-height:100vh;overflow-y:auto;padding:1.2rem .2rem 1rem 0;
font-size:.88em;border-right:1px solid #e2e2e2}
nav.toc .toc-title{font-weight:700;margin:0 0 .4em;font-size:1.05em}
nav.toc ol{margin:0;padding-left:2.1em}nav.toc li{margin:.18em 0}
nav.toc a{color:#1a4d8f;text-decoration:none}nav.toc a:hover{text-decoration:underline}
nav.toc .toc-files{margin-top:1em;color:#555}
main{min-width:0;padding:1rem 0 3rem}
h1{font-size:1.6em;margin:.4em 0}
h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
section{scroll-margin-top:.5rem}
.table-wrap{overflow-x:auto;max-width:100%;margin:1em 0}
table{border-collapse:collapse;font-size:.82em}
caption{text-align:left;font-weight:600;padding:.3em 0;caption-side:top}
th,td{border:1px solid #d0d0d0;padding:.25em .5em;vertical-align:top}
th{background:#f3f3f3}
td.num{text-align:right;font-variant-numeric:tabular-nums}td code{white-space:pre-wrap;word-break:break-word}
td .math-cell{max-width:24em;overflow-x:auto;padding:.35em .1em}
#table-errata td:last-child{min-width:26em}
#table-claims td:last-child{min-width:20em}#table-claims td:nth-child(3){min-width:10em}
#table-claims td:nth-child(5){min-width:9.5em}#table-claims td:nth-child(4){overflow-wrap:anywhere;min-width:12em}
td ul.readings{margin:0;padding-left:1.1em}
.note{font-size:.85em;color:#555;margin-top:-.5em}
figure{margin:1.2em 0}figure img{max-width:100%;height:auto}
figcaption{font-size:.88em;color:#333}
pre{background:#f7f7f7;padding:.6em;overflow-x:auto;font-size:.85em}
.equations{margin:1em 0;padding:.4em .8em;background:#fafafa;border-left:3px solid #c9d6ea}
.equation{display:flex;flex-wrap:wrap;align-items:center;gap:.2em 1.2em;overflow-x:auto;padding:.25em 0}
.equation math{font-size:1.08em;margin:0}
.eq-label{color:#555;font-size:.9em}.eq-note{color:#555;font-size:.85em;font-style:italic}
math{math-style:normal}
.badge{display:inline-block;padding:.05em .45em;border-radius:.7em;border:1px solid;font-size:.92em;
font-weight:600;max-width:15em}
.b-ok{background:#d9f2df;color:#14532d;border-color:#2e7d32}
.b-bad{background:#fadbdd;color:#7f1d1d;border-color:#c62828}
.b-dep{background:#fff1c2;color:#6b4400;border-color:#c99700}
.b-nm{background:#dde6f3;color:#1e3a5f;border-color:#4a6fa5}
.b-ne,.b-other{background:#eeeeee;color:#444;border-color:#9e9e9e}
.b-mis{background:#ffe1c4;color:#7a3300;border-color:#e07b00}
.b-amb{background:#eadcf7;color:#4a2370;border-color:#8e5cc4}
.b-partial{border-style:dashed}
.b-recon{font-style:italic}
td.mark{text-align:center}
#verdict_matrix td:first-child,#verdict_matrix th:first-child{position:sticky;left:0;background:#fff;z-index:1}
#verdict_matrix th:first-child{background:#f3f3f3}
#verdict_matrix td:last-child,#verdict_matrix th:last-child{position:sticky;right:0;background:#fff;z-index:1;
box-shadow:-2px 0 3px rgba(0,0,0,.12);min-width:14em;max-width:18em}
#verdict_matrix th:last-child{background:#f3f3f3}
#verdict_matrix th{font-weight:600;font-size:.92em}
#verdict_matrix td:nth-child(3),#verdict_matrix_reconstruction td:nth-child(3){min-width:12em;max-width:20em;
white-space:normal}
.legend{font-size:.8em;line-height:1.5;margin:.5em 0;display:flex;flex-wrap:wrap;gap:.3em 1em;align-items:center}
.legend-item{max-width:100%}
details.files{margin:1em 0;font-size:.85em}
details.files summary{cursor:pointer;color:#1a4d8f}
details.files ul{columns:2 28em;margin:.4em 0}
@media (max-width:900px){
.layout{display:block}
nav.toc{position:static;max-height:none;border-right:0;border-bottom:1px solid #e2e2e2}
details.files ul{columns:1}
}
@media print{
@page{margin:12mm}
@page wide{size:A4 landscape;margin:10mm}
.table-wrap.wide{page:wide}
nav.toc,.skip{display:none}
.layout{display:block;max-width:none;padding:0}
main{padding:0}
body{font-size:10pt;color:#000}
a{color:inherit;text-decoration:none}
h2{break-after:avoid;page-break-after:avoid;margin-top:1.2em}
caption,.legend{break-after:avoid;page-break-after:avoid}
figure,.equation,img{break-inside:avoid;page-break-inside:avoid}
figure img{max-height:24cm}
tr{break-inside:avoid;page-break-inside:avoid}
table{font-size:7.5pt}th,td{padding:.1em .25em}
#verdict_matrix td,#verdict_matrix th{position:static;box-shadow:none;min-width:0}
.table-wrap,.equation{overflow:visible}
td .math-cell{overflow:hidden}
#table-errata td:last-child{min-width:16em}#table-claims td:last-child{min-width:18em}
details.files{display:none}
.badge{-webkit-print-color-adjust:exact;print-color-adjust:exact}
}
"""
