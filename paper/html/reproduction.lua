-- Pandoc filter of the HTML reproduction document (paper/build_paper.cmake): every verdict word
-- of the claims is marked (a sign and a class, coloured by reproduction.css), in the verdict
-- column of a table and where a claim's paragraph gives it in parentheses after the claim's id.
-- The verdict words come from the document's metadata (`verdicts`, from claims.json), so a
-- verdict word added to the claims is marked without a change here.

local marks = {
  ["reproduced"] = "✓",
  ["not reproduced"] = "✗",
  ["unresolved"] = "?",
  ["inconsistent"] = "≠",
}
local words = {}

local function slug(word)
  return (word:gsub("[^%w]+", "-"))
end

local function badge(word)
  local sign = marks[word] or "•"
  return pandoc.Span({pandoc.Str(sign .. " " .. word)}, pandoc.Attr("", {"verdict", "v-" .. slug(word)}))
end

function Meta(meta)
  if meta.verdicts then
    for _, v in ipairs(meta.verdicts) do
      words[pandoc.utils.stringify(v)] = true
    end
  end
  for w, _ in pairs(marks) do words[w] = true end
end

-- Names with underscores in a table cell may break after an underscore (<wbr>), not mid-word.
local function breakable(el)
  local function html_escape(t)
    return (t:gsub("&", "&amp;"):gsub("<", "&lt;"):gsub(">", "&gt;"))
  end
  local function wbr(t)
    return (html_escape(t):gsub("_", "_<wbr>"))
  end
  if el.t == "Code" and el.text:find("_") then
    return pandoc.RawInline("html", "<code>" .. wbr(el.text) .. "</code>")
  elseif el.t == "Str" and el.text:find("_") then
    return pandoc.RawInline("html", wbr(el.text))
  end
  return nil
end

-- The long table of the claims in full (columns claim, paper, ..., verdict): too many columns of
-- prose for a page, so each row becomes a block of its own: the claim, where the paper makes it,
-- and its statistic with interval, threshold, verdict and what would decide it (the power rule).
local function claims_as_blocks(tbl)
  local head = tbl.head.rows[1]
  if not head then return nil end
  local col = {}
  for i, c in ipairs(head.cells) do col[pandoc.utils.stringify(c.contents)] = i end
  if not (col["claim"] and col["paper"] and col["statistic"] and col["verdict"]) then return nil end
  local function cell(row, name)
    local c = col[name] and row.cells[col[name]]
    if not c or not c.contents[1] then return pandoc.List() end
    return pandoc.List(c.contents[1].content)
  end
  local blocks = pandoc.List()
  for _, body in ipairs(tbl.bodies) do
    for _, row in ipairs(body.body) do
      local verdict = pandoc.utils.stringify(cell(row, "verdict"))
      local line = pandoc.List({pandoc.Strong({pandoc.Str("Statistic:")}), pandoc.Space()})
      line:extend(cell(row, "statistic"))
      line:extend({pandoc.Str(" = "), pandoc.Str(pandoc.utils.stringify(cell(row, "95% interval"))),
                   pandoc.Str("; threshold "), pandoc.Str(pandoc.utils.stringify(cell(row, "threshold"))),
                   pandoc.Str("; "), badge(verdict)})
      local needed = cell(row, "what would decide it (80% power)")
      if #needed > 0 then
        line:extend({pandoc.Str("; what would decide it (80% power): ")})
        line:extend(needed)
      end
      local paper = pandoc.List({pandoc.Strong({pandoc.Str("In the paper:")}), pandoc.Space()})
      paper:extend(cell(row, "paper"))
      blocks:insert(pandoc.Div({pandoc.Para(cell(row, "claim")), pandoc.Para(paper), pandoc.Para(line)},
                               pandoc.Attr("", {"claim-full"})))
    end
  end
  return blocks
end

-- A table's verdict columns (headers starting with "verdict"): the cell's text, if it is one verdict word,
-- becomes its badge.
local function mark_table(tbl)
  local as_blocks = claims_as_blocks(tbl)
  if as_blocks then return as_blocks end
  local column = nil
  local head = tbl.head.rows[1]
  if not head then return nil end
  local columns = {}
  for i, c in ipairs(head.cells) do
    if pandoc.utils.stringify(c.contents):sub(1, 7) == "verdict" then table.insert(columns, i) end
  end
  column = columns[1]
  for _, body in ipairs(tbl.bodies) do
    for _, row in ipairs(body.body) do
      for _, c in ipairs(row.cells) do
        c.contents = pandoc.walk_block(pandoc.Div(c.contents), {Code = breakable, Str = breakable}).content
      end
    end
  end
  if not column then return tbl end
  for _, body in ipairs(tbl.bodies) do
    for _, row in ipairs(body.body) do
      for _, k in ipairs(columns) do
        local c = row.cells[k]
        local text = pandoc.utils.stringify(c.contents)
        if words[text] then c.contents = {pandoc.Plain({badge(text)})} end
      end
    end
  end
  return tbl
end

-- "(word" or "(word1 word2" followed by ")", "),", "):", "," in running text: the word(s) marked.
local function mark_inlines(inlines)
  local out = pandoc.List()
  local i = 1
  while i <= #inlines do
    local el = inlines[i]
    local done = false
    if el.t == "Str" and el.text:sub(1, 1) == "(" then
      for n = 2, 1, -1 do
        local parts, j, ok = {}, i, true
        for k = 1, n do
          local e = inlines[j]
          if not e or e.t ~= "Str" then ok = false break end
          parts[#parts + 1] = e.text
          if k < n then
            if not inlines[j + 1] or inlines[j + 1].t ~= "Space" then ok = false break end
            j = j + 2
          end
        end
        if ok then
          local text = table.concat(parts, " "):sub(2)
          local word, rest = text:match("^([%a ]-)([%),:][%),:]?)$")
          if word and words[word] then
            out:insert(pandoc.Str("("))
            out:insert(badge(word))
            out:insert(pandoc.Str(rest))
            i = j + 1
            done = true
            break
          end
        end
      end
    end
    if not done then
      out:insert(el)
      i = i + 1
    end
  end
  return out
end

-- "+-" of the tables the analysis writes: the sign.
local function plus_minus(el)
  if el.text == "+-" then return pandoc.Str("±") end
end

return {
  {Meta = Meta},
  {Str = plus_minus},
  {Table = mark_table, Inlines = mark_inlines},
}
