/* A wide table on a narrow screen scrolls inside its box; without a cue a reader on a phone sees
   a table cut at the screen's edge and cannot tell that columns are missing.  Mark every scroll
   box whose content is wider than the box (class "scroll-cue": book.css shows a hint above it and
   a shadow on the side that hides columns), and keep the mark current as the reader scrolls or
   the window is resized. */
(function () {
  function boxes() {
    return document.querySelectorAll(".cell_output .output, .cell_output .output > div[style*='overflow-x'], .pst-scrollable-table-container");
  }
  function mark(box) {
    const wide = box.scrollWidth > box.clientWidth + 1;
    box.classList.toggle("scroll-cue", wide);
    box.classList.toggle("scroll-cue-end", wide && box.scrollLeft + box.clientWidth >= box.scrollWidth - 1);
  }
  function markAll() { boxes().forEach(mark); }
  document.addEventListener("DOMContentLoaded", function () {
    boxes().forEach(function (b) { b.addEventListener("scroll", function () { mark(b); }, {passive: true}); });
    markAll();
  });
  window.addEventListener("load", markAll);
  window.addEventListener("resize", markAll);
})();
